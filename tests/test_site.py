"""A site as the field describes it (energy/site.py): the awesIO wind resource and power curves
that AWESPA 1.0.0 writes, read as they are, and the AEP by profile against AWESPA's own code on
its own example (../shared/reference/awespa, MIT; skipped where ../shared is absent)."""

import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from awesopt.cli import main
from awesopt.curve.csv_reader import read_power_curve
from awesopt.energy.site import read_power_curves, read_profiled_resource, site_yield
from awesopt.errors import DataError
from awesopt.model.units import MWH

AWESPA = Path(__file__).resolve().parents[2] / "shared" / "reference" / "awespa"
needs_awespa = pytest.mark.skipif(not AWESPA.is_dir(), reason="../shared/reference/awespa absent")


def awespa_aep():
    """AWESPA's own ``calculate_aep``, loaded from its file (a client nobody here wrote)."""
    spec = importlib.util.spec_from_file_location("awespa_aep", AWESPA / "aep.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.calculate_aep


@needs_awespa
def test_awespas_wind_resource_is_read_as_it_is():
    resource = read_profiled_resource(AWESPA / "wind_resource.yml")
    assert resource.reference_height == 200.0
    assert [p.id for p in resource.profiles] == list(range(1, 9))
    assert resource.probability.shape == (8, 50, 10)
    assert resource.probability.sum() == pytest.approx(1.0)          # the file's percent / 100
    raw = yaml.safe_load((AWESPA / "wind_resource.yml").read_text())
    assert resource.weight(0) == pytest.approx(
        np.sum(raw["probability_matrix"]["data"][0]) / 100)
    profile = resource.profiles[0]
    assert profile.u[list(profile.altitudes).index(200.0)] == pytest.approx(1.0)  # normalised there


@needs_awespa
def test_the_aep_of_awespas_curves_at_its_site_is_awespas_within_one_percent(capsys):
    theirs = awespa_aep()(AWESPA / "inertiafree_qsm_power_curves.yml",
                          AWESPA / "wind_resource.yml")["annual_energy_production"]
    assert theirs["total"]["aep_mwh"] == pytest.approx(37.92, abs=0.01)   # AWESPA's example
    _, curves = read_power_curves(AWESPA / "inertiafree_qsm_power_curves.yml")
    ours = site_yield(curves, read_profiled_resource(AWESPA / "wind_resource.yml"))
    # awesopt reads each curve as a shape-preserving cubic, zero beyond its last point; AWESPA
    # reads it linearly at its bin centres and holds the last value beyond 25 m/s: -0.42 %
    assert ours.total / MWH == pytest.approx(theirs["total"]["aep_mwh"], rel=0.01)
    by_profile = {p["profile_id"]: p["aep_mwh"] for p in theirs["by_profile"]}
    for profile, energy in ours.by_profile.items():
        assert energy / MWH == pytest.approx(by_profile[profile], rel=0.02, abs=0.02)
    assert ours.by_direction.sum() == pytest.approx(ours.total, rel=1e-12)
    assert ours.by_speed.sum() == pytest.approx(ours.total, rel=1e-12)
    code = main(["aep", "--power-curve", str(AWESPA / "inertiafree_qsm_power_curves.yml"),
                 "--wind-resource", str(AWESPA / "wind_resource.yml")])
    printed = capsys.readouterr().out
    total = next(line for line in printed.splitlines() if line.startswith("total"))
    assert code == 0 and total.split() == ["total", "1.0000", f"{ours.total / MWH:.2f}"]


def _resource(**changes) -> dict:
    doc = {"metadata": {"name": "site A", "schema": "wind_resource_schema.yml",
                        "reference_height": 100.0, "n_clusters": 2},
           "altitudes": [10.0, 100.0],
           "wind_speed_bins": {"bin_edges": [0.0, 5.0, 10.0, 15.0]},
           "wind_direction_bins": {"bin_edges": [0.0, 180.0, 360.0]},
           "clusters": [{"id": 1, "u_normalized": [0.8, 1.0], "v_normalized": [0, 0]},
                        {"id": 2, "u_normalized": [0.7, 1.0], "v_normalized": [0.1, 0]}],
           "probability_matrix": {"data": [[[10, 10], [20, 10], [0, 10]],
                                           [[10, 0], [10, 10], [5, 5]]]}}
    for key, value in changes.items():
        target, *path = key.split(".")
        node = doc
        for part in [target, *path][:-1]:
            node = node[int(part)] if isinstance(node, list) else node[part]
        last = [target, *path][-1]
        node[int(last) if isinstance(node, list) else last] = value
    return doc


def test_percent_and_fractions_clusters_and_profiles_read_alike(tmp_path):
    percent = tmp_path / "percent.yml"
    percent.write_text(yaml.safe_dump(_resource()))
    doc = _resource()
    doc["profiles"] = doc.pop("clusters")
    doc["probability_matrix"]["data"] = (np.array(doc["probability_matrix"]["data"]) / 100).tolist()
    fractions = tmp_path / "fractions.yml"
    fractions.write_text(yaml.safe_dump(doc))
    a, b = read_profiled_resource(percent), read_profiled_resource(fractions)
    np.testing.assert_allclose(a.probability, b.probability)
    assert a.weight(0) == pytest.approx(0.6) and a.speed_resource(0).probabilities == \
        pytest.approx((20 / 60, 30 / 60, 10 / 60))


@pytest.mark.parametrize("changes, message", [
    ({"clusters.1.u_normalized": [1.0]}, r"profiles\[1\]: 1 u and 2 v values for 2 altitudes"),
    ({"probability_matrix.data": [[[10, 10], [20, 10], [0, 10]], [[10, 0], [10, 10], [5, 6]]]},
     "probability_matrix.data sums to 101, expected 1 \\(fractions\\) or 100 \\(percent\\)"),
    ({"wind_speed_bins": {"bin_edges": [-1.0, 5.0, 10.0, 15.0]}},
     "wind_speed_bins.bin_edges: a negative wind speed, -1 m/s"),
    ({"probability_matrix.data": [[[10, 10], [20, 10]], [[10, 0], [10, 10]]]},
     r"has shape \(2, 2, 2\), expected \(2, 3, 2\)"),
    ({"metadata.reference_height": "high"}, "metadata.reference_height: expected"),
])
def test_a_bad_wind_resource_is_one_line_naming_the_key(tmp_path, changes, message):
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump(_resource(**changes)))
    with pytest.raises(DataError, match=message):
        read_profiled_resource(path)


def test_a_wind_resource_of_a_gigabyte_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "huge.yml"
    with path.open("wb") as fh:
        fh.truncate(1 << 30)                                  # sparse: no gigabyte written
    with pytest.raises(DataError, match="is 1073741824 bytes, more than the 16 MiB"):
        read_profiled_resource(path)


#: The recorded ap2 curve (benchmarks/power_curve.py --record), read as a run's own CSV.
RECORD = Path(__file__).resolve().parents[1] / "benchmarks" / "records" / "power_curve_ap2.csv"
SCHEMA = Path(__file__).parent / "data" / "power_curves_schema.yml"


def _recorded_assessment(resources):
    from awesopt import load_preset
    from awesopt.curve.power_curve import PowerCurve
    from awesopt.curve.records import points_from_csv
    from awesopt.energy.assessment import Assessment, yields_of

    curve = PowerCurve(points_from_csv(RECORD.read_text(), str(RECORD)))
    return Assessment(load_preset("ap2"), curve, yields_of(curve, resources))


def test_the_power_curve_awesopt_writes_is_awesios_current_layout_and_reads_back(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    from awesopt.outputs.awesio import write_awesio

    study = _recorded_assessment([])
    written = write_awesio(study, tmp_path / "power_curve.awesio.yml")
    assert [p.name for p in written] == ["power_curve.awesio.yml", "power_curve.awesio.npz"]
    doc = yaml.safe_load(written[0].read_text())
    jsonschema.validate(doc, yaml.safe_load(SCHEMA.read_text()))     # awesIO 120b741's schema
    height, (curve,) = read_power_curves(written[0])
    assert height == 10.0
    pc = study.power_curve
    w, p = pc.verified_curve()
    beyond = [q.wind_speed_reference for q in pc.points if q.wind_speed_reference > w[-1]]
    np.testing.assert_array_equal(curve.wind_speeds, [*w, *beyond])
    np.testing.assert_array_equal(curve.power, [*p, *[0.0] * len(beyond)])
    assert beyond == [22.0, 23.0, 24.0, 25.0]                  # above the envelope's 21.33 m/s


@needs_awespa
def test_awespa_reads_the_power_curve_awesopt_writes_and_its_aep_agrees_with_awesopts(tmp_path):
    from awesopt.energy import wind_resource as wr
    from awesopt.energy.aep import energy_yield
    from awesopt.outputs.awesio import write_awesio

    resource = wr.iec_class("I")                    # Rayleigh, mean 10 m/s at 10 m
    study = _recorded_assessment([resource])
    (curve_file, _) = write_awesio(study, tmp_path / "power_curve.awesio.yml")
    # the same wind as one awesIO profile in 0.25 m/s bins, one direction, in percent as AWESPA
    edges = np.arange(0.0, 40.0 + 1e-9, 0.25)
    percent = 100.0 * np.diff(resource.cdf(edges))
    site = {"metadata": {"reference_height": 10.0, "n_profiles": 1, "n_wind_direction_bins": 1,
                         "wind_direction_bin_width": 360.0},
            "altitudes": [10.0, 100.0],
            "wind_speed_bins": {"bin_edges": edges.tolist(),
                                "bin_centers": (0.5 * (edges[1:] + edges[:-1])).tolist()},
            "wind_direction_bins": {"bin_edges": [0.0, 360.0], "bin_centers": [180.0]},
            "profiles": [{"id": 1, "u_normalized": [1.0, 1.5], "v_normalized": [0.0, 0.0]}],
            "probability_matrix": {"data": percent.reshape(1, -1, 1).tolist()}}
    (tmp_path / "site.yml").write_text(yaml.safe_dump(site))
    theirs = awespa_aep()(curve_file, tmp_path / "site.yml")["annual_energy_production"]
    w, p = study.power_curve.verified_curve()
    ours = energy_yield(w, p, resource).annual_energy / MWH
    assert ours == pytest.approx(study.yields[0].annual_energy / MWH) and ours > 60.0
    # AWESPA reads the curve linearly at each bin's centre, awesopt integrates the cubic: 66.42
    # against 66.31 MWh (+0.17 %; classes II and III -0.02 % and -0.11 %)
    assert ours == pytest.approx(66.31, abs=0.01)
    assert theirs["total"]["aep_mwh"] == pytest.approx(ours, rel=0.005)


def _site_file(path: Path) -> Path:
    """A small awesIO site as AWESPA writes one (profiles, bins, a probability matrix in
    percent), of awesopt's own making: the log law of the AP2's site and a veering profile
    (20 deg east from 100 to 500 m), at a reference height of 100 m, wind speeds 15 to 15.5 m/s
    (about 10 m/s at the AP2's 10 m), two direction sectors."""
    h = np.arange(10.0, 601.0, 10.0)
    speed = np.log(h / 0.1) / np.log(100.0 / 0.1)
    turn = np.radians(np.clip((h - 100.0) / 400.0, 0.0, 1.0) * 20.0)
    percent = np.array([[[20.0, 10.0], [15.0, 5.0], [10.0, 5.0]],
                        [[10.0, 5.0], [5.0, 5.0], [5.0, 5.0]]])
    document = {
        "metadata": {"name": "two profiles", "schema": "wind_resource_schema.yml",
                     "reference_height": 100.0, "n_profiles": 2},
        "altitudes": h.tolist(),
        # three bins: AWESPA reads a curve of as many speeds as bins at the bins' centres
        "wind_speed_bins": {"bin_edges": [15.0, 15.2, 15.3, 15.5],
                            "bin_centers": [15.1, 15.25, 15.4]},
        "wind_direction_bins": {"bin_edges": [0.0, 180.0, 360.0], "bin_centers": [90.0, 270.0]},
        "profiles": [{"id": 1, "u_normalized": speed.tolist(), "v_normalized": [0.0] * h.size},
                     {"id": 2, "u_normalized": (speed * np.cos(turn)).tolist(),
                      "v_normalized": (speed * np.sin(turn)).tolist()}],
        "probability_matrix": {"data": percent.tolist()},
    }
    path.write_text(yaml.safe_dump(document))
    return path


def test_a_sites_first_profile_starts_from_the_presets_seeds_moved_to_its_wind(tmp_path):
    from awesopt import load_preset
    from awesopt.config import replace
    from awesopt.cycle.seeds import moved_seeds
    from awesopt.energy.site import read_profiled_resource
    from awesopt.study.run import first_base
    from awesopt.study.site import profile_configuration, site_study

    resource = read_profiled_resource(_site_file(tmp_path / "site.yml"))
    study = site_study(load_preset("ap2"), resource, [7.5, 15.0, 30.0])
    # the log law of the AP2's site at 100 m: 1.5 times its speed at 10 m (ln 1000 / ln 100)
    # at any altitude, so each speed takes the seed at two thirds of it
    first = first_base(study)
    assert {w: c.wind_speed_reference for w, c in first.items()} == {7.5: 5.0, 15.0: 10.0,
                                                                     30.0: 20.0}
    assert all(c.verified for c in first.values())
    # a system that is no preset's but for its site has no seeds to start from
    heavier = replace(load_preset("ap2"), aircraft={"mass": 40.0})
    assert moved_seeds(profile_configuration(heavier, resource, 0), [15.0]) is None


@pytest.mark.slow
def test_a_site_is_a_power_curve_per_profile_and_its_aep_what_awespa_computes(tmp_path):
    site_file = _site_file(tmp_path / "site.yml")
    out = tmp_path / "out"
    code = main(["assess", "--wind-resource", str(site_file), "--wind-speeds", "15", "15.5",
                 "0.5", "--intervals", "30", "--out", str(out)])
    assert code == 0
    record = json.loads((out / "site.json").read_text())
    assert [p["profile_id"] for p in record["by_profile"]] == [1, 2]
    assert [p["probability"] for p in record["by_profile"]] == pytest.approx([0.65, 0.35])
    assert record["by_wind_speed"]["bin_edges_m_s"] == [15.0, 15.2, 15.3, 15.5]
    total = record["annual_energy_MWh"]
    assert sum(p["annual_energy_MWh"] for p in record["by_profile"]) == pytest.approx(total)
    assert sum(record["by_direction"]["annual_energy_MWh"]) == pytest.approx(total)
    assert sum(record["by_wind_speed"]["annual_energy_MWh"]) == pytest.approx(total)
    # each profile's curve is its own case, the second from the first's cycles
    table = (out / "study.csv").read_text().splitlines()
    assert len(table) == 3 and "The site: two profiles" in (out / "study.html").read_text()
    assert (out / "site.png").stat().st_size > 10_000
    jsonschema = pytest.importorskip("jsonschema")
    curves_doc = yaml.safe_load((out / "power_curves.awesio.yml").read_text())
    jsonschema.validate(curves_doc, yaml.safe_load(SCHEMA.read_text()))     # one per profile
    assert [c["profile_id"] for c in curves_doc["power_curves"]] == [1, 2]
    assert record["households"] == pytest.approx(total * 1e3 / 3500.0)    # 3500 kWh each
    curves = [read_power_curve(out / "cases" / key / "power_curve.csv")
              for key in ("00-profile-1", "01-profile-2")]
    for w, p in curves:
        np.testing.assert_array_equal(w, [15.0, 15.5])
    # the log-law profile is the ap2 preset's wind: its curve is the ap2 optimum's family, from
    # the preset's seeds (10.22 kW at 10 m/s at 10 m on this grid; its cold search alone found a
    # family 14.7 % below, docs/tuning.md)
    assert curves[0][1][0] == pytest.approx(10219.69, rel=2e-3)
    with open(out / "cases" / "00-profile-1" / "power_curve.csv", newline="") as fh:
        first = next(csv.DictReader(fh))
    assert first["family"] == "the shipped curve at 10 m/s"
    # by hand: each profile's curve is linear between its two points, so each bin's energy is
    # its probability times the power at its centre, times a year
    hours = 8760.0
    expected = sum(
        (share / 100.0) * np.interp(centre, w, p) * hours / 1e6
        for (w, p), rows in zip(curves, [[[20, 10], [15, 5], [10, 5]], [[10, 5], [5, 5], [5, 5]]])
        for centre, row in zip((15.1, 15.25, 15.4), rows) for share in row)
    assert total == pytest.approx(expected, rel=1e-9)
    # the veering profile's curve is not the log law's
    assert abs(curves[1][1][0] / curves[0][1][0] - 1) > 1e-4
    if AWESPA.is_dir():                 # AWESPA's own code on our curves and the same site
        theirs = awespa_aep()(out / "power_curves.awesio.yml", site_file)
        assert theirs["annual_energy_production"]["total"]["aep_mwh"] == pytest.approx(
            total, rel=1e-6)
