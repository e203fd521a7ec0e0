"""AEP, capacity factor and households: closed forms and the paper's Table I (Fig. 8 curve)."""

from pathlib import Path

import numpy as np
import pytest
from scipy import integrate
from scipy.interpolate import PchipInterpolator

from awesopt.curve.csv_reader import read_power_curve
from awesopt.energy import aep
from awesopt.energy import wind_resource as wr
from awesopt.model.units import KWH, MWH

DATA = Path(__file__).parent / "data" / "fig8_power_curve_digitized.csv"
HALF = Path(__file__).parent / "data" / "ap2_power_curve_half_m_s.csv"


def recorded_curve():
    """The verified points of the ap2 curve on the 0.5 m/s grid (tests/data/README.md) [m/s], [W]."""
    return read_power_curve(HALF)


def fig8():
    data = np.loadtxt(DATA, delimiter=",", comments="#", skiprows=3)
    return data[:, 0], data[:, 1] * 1e3


def test_table1_class_1a_from_the_digitized_fig8_curve():
    # PC2017 Table I, class 1A: AEP 58 MWh, c_f 64 %, 16 households; AP2.md's re-integration of
    # the digitized curve (Rayleigh mean 10 m/s, nothing beyond cut-out): 58.3 MWh, 64.6 % with
    # P_max = 10.3 kW
    w, p = fig8()
    y = aep.energy_yield(w, p, wr.iec_class("1A"), rated_power=10.3e3)
    assert y.annual_energy / MWH == pytest.approx(58.3, rel=0.01)
    assert y.capacity_factor == pytest.approx(0.646, abs=0.0065)
    # Table I counts whole households served: floor(58.3 / 3.5) = 16 (and floor(49 / 3.5) = 14)
    assert y.households == pytest.approx(16.65, abs=0.2) and int(y.households) == 16


def test_class_2a_discrepancy_of_ap2_md():
    # Table I's 49 MWh for 2A needs a mean of about 8.0 m/s (48.8 MWh); IEC class II (8.5 m/s)
    # gives 51.8 MWh
    w, p = fig8()
    assert aep.annual_energy(w, p, wr.iec_class("2A")) / MWH == pytest.approx(51.8, rel=0.01)
    assert aep.annual_energy(w, p, wr.rayleigh(8.0)) / MWH == pytest.approx(48.8, rel=0.01)


def test_constant_power_gives_8760_hours_times_power_over_the_curve_range():
    w = np.array([0.0, 100.0])
    p = np.array([5e3, 5e3])
    assert aep.annual_energy(w, p, wr.rayleigh(8.0)) == pytest.approx(8760 * 3600 * 5e3, rel=1e-9)


@pytest.mark.parametrize("resource", [wr.weibull(2.2, 9.5),
                                      wr.histogram_of(np.linspace(0.3, 23.0, 400) ** 1.1 % 24, "h")])
def test_exact_integral_matches_quadrature_of_the_interpolated_curve(resource):
    w, p = fig8()
    cubic = PchipInterpolator(w, p)
    readings = {"pchip": cubic, "linear": lambda x: np.interp(x, w, p)}
    for kind, curve in readings.items():
        f = lambda x: curve(x) * resource.pdf(x)
        expected = sum(integrate.quad(f, a, b, limit=200)[0] for a, b in zip(w[:-1], w[1:]))
        assert aep.mean_power(w, p, resource, kind) == pytest.approx(expected, rel=1e-7), kind


def test_a_straight_curve_reads_the_same_both_ways_and_has_no_interpolation_error():
    w = np.array([3.0, 5.0, 9.0, 14.0])
    p = 400.0 * w - 900.0
    r = wr.rayleigh(8.0)
    assert aep.mean_power(w, p, r) == pytest.approx(aep.mean_power(w, p, r, "linear"), rel=1e-12)
    assert np.max(aep.interpolation_errors(w, p, r)) < 1e-9 * aep.annual_energy(w, p, r)


def test_the_interpolation_error_is_the_gap_between_the_two_readings_segment_by_segment():
    w, p = fig8()
    r = wr.rayleigh(10.0)
    errors = aep.interpolation_errors(w, p, r)
    assert errors.shape == (w.size - 1,) and np.all(errors >= 0)
    gap = abs(aep.annual_energy(w, p, r) - aep.annual_energy(w, p, r, "linear"))
    assert gap <= errors.sum() + 1.0
    assert aep.energy_yield(w, p, r).interpolation_error == pytest.approx(errors.sum())


def test_a_1_m_s_grid_read_by_the_cubic_keeps_the_recorded_curves_aep():
    # the recorded ap2 curve (0.5 m/s): its 1 m/s points read by the shape-preserving cubic give
    # the AEP within 0.03 %; read linearly, 0.14 % low (issue 22's measurement)
    w, p = recorded_curve()
    coarse = np.isclose(w % 1.0, 0.0)
    r = wr.iec_class("I")
    full = aep.annual_energy(w, p, r)
    assert aep.annual_energy(w[coarse], p[coarse], r) == pytest.approx(full, rel=3e-4)
    assert aep.annual_energy(w[coarse], p[coarse], r, "linear") / full - 1 == pytest.approx(
        -0.0016, abs=0.0004)


def test_nothing_counts_beyond_cut_out_and_negative_power_counts():
    w, p = fig8()
    r = wr.rayleigh(10.0)
    cut = w <= 10.0
    partial = aep.mean_power(w[cut], p[cut], r)
    full = aep.mean_power(w, p, r)
    assert partial < full
    below = w <= 2.5   # all negative: -0.45 to -0.16 kW
    assert aep.mean_power(w[below], p[below], r) < 0


def test_bin_method_agrees_within_the_bin_error():
    w, p = fig8()
    r = wr.rayleigh(10.0)
    exact = aep.annual_energy(w, p, r)
    bins = aep.annual_energy_bins(w, p, r)
    # trapezoid in probability vs exact: second-order in the bin width (0.5 to 1 m/s here)
    assert bins == pytest.approx(exact, rel=0.005)
    # and the bin method converges to the exact value when the same curve is sampled finer
    fine = np.linspace(w[0], w[-1], 2000)
    assert aep.annual_energy_bins(fine, PchipInterpolator(w, p)(fine), r) == pytest.approx(exact, rel=1e-5)


def test_energy_per_bin_matches_a_quadrature_of_each_bin():
    w, p = fig8()
    r = wr.rayleigh(10.0)
    bins = aep.energy_per_bin(w, p, r)
    cubic = PchipInterpolator(w, p)
    expected = [8760 * 3600 * integrate.quad(lambda x: cubic(x) * r.pdf(x), a, b)[0]
                for a, b in zip(w[:-1], w[1:])]
    np.testing.assert_allclose(bins, expected, rtol=1e-7, atol=1e3)


def test_rated_power_defaults_to_the_curve_maximum_and_households():
    w, p = fig8()
    y = aep.energy_yield(w, p, wr.rayleigh(10.0))
    assert y.rated_power == pytest.approx(10.31e3)
    assert y.households == pytest.approx(y.annual_energy / (3500 * KWH))


def test_bad_curves():
    with pytest.raises(ValueError, match="increase strictly"):
        aep.mean_power([1.0, 1.0, 2.0], [0, 1, 2], wr.rayleigh(8))
    with pytest.raises(ValueError, match="non-finite"):
        aep.mean_power([1.0, 2.0], [0, np.nan], wr.rayleigh(8))
