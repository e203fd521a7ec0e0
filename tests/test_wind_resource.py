import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

from awesopt import load_preset
from awesopt.config import ConfigError
from awesopt.energy import wind_resource as wr
from awesopt.errors import DataError
from awesopt.model import atmosphere


def test_rayleigh_is_weibull_k2_with_scale_from_the_mean():
    r = wr.rayleigh(10.0)
    assert r.shape == 2.0 and r.scale == pytest.approx(2 * 10 / math.sqrt(math.pi))
    assert r.mean == pytest.approx(10.0)
    w = np.linspace(0, 30, 7)
    np.testing.assert_allclose(r.pdf(w), wr.weibull_pdf(w, 2.0, 20 / math.sqrt(math.pi)))
    # Rayleigh density in its own form: (pi w / (2 V^2)) exp(-pi w^2 / (4 V^2))
    np.testing.assert_allclose(r.pdf(w), np.pi * w / 200 * np.exp(-np.pi * w**2 / 400))


def test_density_integrates_to_one_and_partial_mean_is_exact():
    r = wr.weibull(1.8, 9.0)
    assert integrate.quad(r.pdf, 0, np.inf)[0] == pytest.approx(1.0, abs=1e-9)
    assert r.partial_mean(3.0, 12.0) == pytest.approx(integrate.quad(lambda w: w * r.pdf(w), 3, 12)[0], rel=1e-9)
    assert r.partial_mean(0.0, np.inf) == pytest.approx(r.mean)
    # E[w^2] = A^2 Gamma(1 + 2/k); and each moment on an interval by quadrature
    assert r.partial_moment(0.0, np.inf, 2) == pytest.approx(81.0 * math.gamma(1 + 2 / 1.8))
    for n in range(4):
        expected = integrate.quad(lambda w: w ** n * r.pdf(w), 3, 12)[0]
        assert r.partial_moment(3.0, 12.0, n) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("name, mean", [("I", 10.0), ("II", 8.5), ("III", 7.5), ("1A", 10.0),
                                        ("2A", 8.5), ("iii", 7.5)])
def test_iec_classes(name, mean):
    assert wr.iec_class(name).mean == pytest.approx(mean)


def test_iec_class_mean_override_and_bad_class():
    assert wr.iec_class("II", mean=8.0).mean == pytest.approx(8.0)
    with pytest.raises(ConfigError, match="wind class 'IV': allowed values are I, II, III"):
        wr.iec_class("IV")
    with pytest.raises(ConfigError, match="mean wind speed = -1"):
        wr.rayleigh(-1)


def test_weibull_fit_recovers_known_parameters():
    rng = np.random.default_rng(7)
    sample = 8.0 * rng.weibull(2.3, size=20000)
    k, a = wr.fit_weibull(sample)
    assert k == pytest.approx(2.3, rel=0.02)
    assert a == pytest.approx(8.0, rel=0.01)


def test_measured_series_is_shifted_to_the_reference_height_then_fitted(tmp_path):
    site = load_preset("ap2").system.site
    rng = np.random.default_rng(3)
    at_10m = 7.0 * rng.weibull(2.0, size=5000)
    at_80m = at_10m * atmosphere.wind_speed(site, 80.0, 1.0)
    path = tmp_path / "mast.csv"
    path.write_text("time,speed_80m\n" + "\n".join(f"{i},{v}" for i, v in enumerate(at_80m)))
    res = wr.from_measurements(path, 80.0, site, column="speed_80m")
    k, a = wr.fit_weibull(at_10m)
    assert res.shape == pytest.approx(k, rel=1e-6) and res.scale == pytest.approx(a, rel=1e-6)
    assert res.scale == pytest.approx(7.0, rel=0.03)


def test_measured_series_errors(tmp_path):
    site = load_preset("ap2").system.site
    path = tmp_path / "two.csv"
    path.write_text("a,b\n1,2\n3,4\n")
    with pytest.raises(DataError, match="found 2 numeric columns"):
        wr.from_measurements(path, 10.0, site)
    with pytest.raises(DataError, match="no column 'c'"):
        wr.from_measurements(path, 10.0, site, column="c")
    with pytest.raises(DataError, match="at least 10"):
        wr.from_measurements(path, 10.0, site, column="a")
    with pytest.raises(DataError, match="cannot read"):
        wr.from_measurements(tmp_path / "none.csv", 10.0, site)
    latin1 = tmp_path / "latin1.csv"
    latin1.write_bytes("v\u00e9nt_m_s\n5.0\n6.0\n".encode("latin-1"))
    with pytest.raises(DataError, match=r"latin1\.csv: the wind data is not UTF-8 text \(byte 0xe9"):
        wr.from_measurements(latin1, 10.0, site)


def test_an_iec_class_mean_at_hub_height_moves_to_the_reference_height_along_the_profile():
    # AP2 site: log law, z0 = 0.1 m (hand value: ln(10/0.1)/ln(100/0.1) = 4.6052/6.9078 = 0.6667)
    site = load_preset("ap2").system.site
    at_100 = wr.iec_class("I", height=100.0, site=site)
    ratio = math.log(site.reference_height / site.roughness_length) / math.log(100.0 / site.roughness_length)
    assert at_100.mean == pytest.approx(10.0 * ratio, rel=1e-12)
    assert "mean 10 m/s at 100 m" in at_100.name
    assert wr.iec_class("I", height=site.reference_height, site=site).mean == pytest.approx(10.0)
    with pytest.raises(ValueError, match="site"):
        wr.iec_class("I", height=100.0)
    with pytest.raises(ConfigError, match="class mean height"):
        wr.iec_class("I", height=-5.0, site=site)


# ---- measured distributions used as they are -------------------------------------------------

def test_a_histogram_resource_integrates_in_closed_form():
    from scipy import integrate

    h = wr.HistogramResource("t", (0.0, 1.0, 3.0, 6.0), (1.0, 2.0, 3.0))
    assert h.probabilities == pytest.approx((1 / 6, 2 / 6, 3 / 6))       # normalised
    assert h.cdf([0.0, 1.0, 2.0, 6.0, 7.0]) == pytest.approx([0, 1 / 6, 1 / 3, 1, 1])
    by_quadrature = integrate.quad(lambda w: w * h.pdf(w), 0.5, 4.0, points=[1.0, 3.0])[0]
    assert h.partial_mean(0.5, 4.0) == pytest.approx(by_quadrature, rel=1e-10)
    # third moment by hand: bins' densities 1/6, 1/6, 1/6 on [0.5, 1], [1, 3], [3, 4]
    by_hand = (1 / 6) * ((1 - 0.5 ** 4) + (81 - 1) + (256 - 81)) / 4
    assert h.partial_moment(0.5, 4.0, 3) == pytest.approx(by_hand, rel=1e-12)
    assert h.mean == pytest.approx((0.5 * 1 + 2.0 * 2 + 4.5 * 3) / 6)


def test_a_fine_histogram_of_a_weibull_gives_the_weibulls_aep():
    from awesopt.energy.aep import annual_energy

    weibull = wr.iec_class("I")
    edges = np.arange(0.0, 60.0 + 1e-9, 0.05)
    fine = wr.HistogramResource("binned", tuple(edges), tuple(np.diff(weibull.cdf(edges))))
    w, p = np.array([3.0, 10.0, 20.0]), np.array([0.0, 10e3, 10e3])
    assert annual_energy(w, p, fine) == pytest.approx(annual_energy(w, p, weibull), rel=1e-4)


def test_a_time_series_used_as_measured_gives_the_mean_of_its_powers():
    from scipy.interpolate import PchipInterpolator

    from awesopt.energy.aep import HOURS_PER_YEAR, annual_energy

    samples = np.random.default_rng(7).weibull(2.0, 20000) * 9.0
    measured = wr.histogram_of(samples, "series")
    w, p = np.array([3.0, 10.0, 20.0]), np.array([0.0, 10e3, 10e3])
    inside = (samples >= w[0]) & (samples <= w[-1])
    powers = np.where(inside, PchipInterpolator(w, p)(np.clip(samples, w[0], w[-1])), 0.0)
    direct = HOURS_PER_YEAR * 3600.0 * np.mean(powers)
    assert annual_energy(w, p, measured) == pytest.approx(direct, rel=2e-3)


def test_measured_histograms_and_awesio_files_are_read_as_they_are(tmp_path):
    import yaml

    from awesopt.energy.site import read_awesio

    path = tmp_path / "hist.csv"
    path.write_text("wind_m_s,hours\n2,1000\n4,3000\n6,2500\n8,1500\n")
    h = wr.read_histogram(path)
    assert h.edges == (1.0, 3.0, 5.0, 7.0, 9.0)
    assert h.probabilities == pytest.approx((1 / 8, 3 / 8, 2.5 / 8, 1.5 / 8))
    site = load_preset("ap2").system.site
    doc = {"metadata": {"name": "site A", "schema": "wind_resource_schema.yml",
                        "reference_height_m": site.reference_height, "n_clusters": 2},
           "altitudes": [10.0, 100.0],
           "wind_speed_bins": {"bin_edges_m_s": [0.0, 5.0, 10.0, 15.0]},
           "clusters": [{"id": 1, "u_normalized": [1, 1.3], "v_normalized": [0, 0]},
                        {"id": 2, "u_normalized": [1, 1.2], "v_normalized": [0, 0]}],
           "probability_matrix": {"data": [[[0.1, 0.1], [0.2, 0.1], [0.0, 0.1]],
                                           [[0.1, 0.0], [0.1, 0.1], [0.05, 0.05]]]}}
    (tmp_path / "resource.yml").write_text(yaml.safe_dump(doc))
    a = read_awesio(tmp_path / "resource.yml", site)
    assert a.edges == (0.0, 5.0, 10.0, 15.0)
    assert a.probabilities == pytest.approx(np.array([0.3, 0.5, 0.2]))   # clusters, directions summed
    doc["metadata"]["reference_height_m"] = 100.0
    (tmp_path / "other.yml").write_text(yaml.safe_dump(doc))
    with pytest.raises(DataError, match="its reference height is 100 m, the site's 10 m"):
        read_awesio(tmp_path / "other.yml", site)


def test_the_aep_command_takes_a_histogram_and_an_awesio_file(tmp_path, capsys):
    from awesopt.cli import main

    hist = tmp_path / "hist.csv"
    hist.write_text("wind_m_s,hours\n" + "".join(f"{w},{100 * w * (20 - w)}\n"
                                                 for w in range(1, 20)))
    fig8 = Path(__file__).parent / "data" / "fig8_power_curve_digitized.csv"
    assert main(["aep", "--power-curve", str(fig8), "--wind-histogram", str(hist)]) == 0
    assert "measured histogram (hist.csv)" in capsys.readouterr().out
