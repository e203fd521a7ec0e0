"""The quasi-steady model: Loyd's limit by hand, the tether drag's fixed point, the envelope's
proved wind limit, determinism, and its ratio to the optimal-control curve of the AP2."""

import csv
import math
from pathlib import Path

import pytest

from awesopt import load_preset
from awesopt.config import replace
from awesopt.model import aerodynamics, tether
from awesopt.model.feasibility import highest_feasible_wind_speed
from awesopt.qsm.cycle import closure_margin, cycle_power, optimal_curve, optimal_cycle
from awesopt.qsm.phases import phase, wing_coefficients

AP2 = load_preset("ap2").system
NO_TETHER_DRAG = replace(load_preset("ap2"), tether={"drag_coefficient": 0.0}).system
RECORD = Path(__file__).parent.parent / "benchmarks" / "records" / "power_curve_ap2.csv"


def test_reeling_out_at_a_third_of_the_wind_without_tether_drag_is_loyds_limit():
    # P = (2/27) rho S (w cos beta)^3 C_L^3 / C_D^2 (1 + 1/G^2)^(3/2) at v_r = w cos(beta) / 3
    alpha, elevation, length = 0.25, 0.4, 300.0
    wind = phase(NO_TETHER_DRAG, 8.0, alpha, elevation, length, 0.0).wind_speed
    radial = wind * math.cos(elevation)
    p = phase(NO_TETHER_DRAG, 8.0, alpha, elevation, length, radial / 3.0)
    lift, drag = wing_coefficients(AP2, alpha)
    assert p.lift_to_drag == pytest.approx(lift / drag, rel=1e-12)
    loyd = aerodynamics.loyd_power_limit(AP2.site.air_density, AP2.aircraft.wing_area, radial,
                                         lift**3 / drag**2)
    assert p.power_mechanical == pytest.approx(loyd * (1 + drag**2 / lift**2) ** 1.5, rel=1e-12)
    assert p.airspeed == pytest.approx(2 / 3 * radial * math.hypot(1.0, lift / drag), rel=1e-12)
    # ... and a third of the wind is the best reel speed
    for other in (0.9 * radial / 3.0, 1.1 * radial / 3.0):
        assert phase(NO_TETHER_DRAG, 8.0, alpha, elevation, length, other).power_mechanical < \
            p.power_mechanical


def test_the_tether_drag_is_eq_19_at_the_apparent_winds_own_angle():
    alpha, elevation, length = 0.25, 0.4, 600.0
    p = phase(AP2, 10.0, alpha, elevation, length, 3.0)
    lift, drag = wing_coefficients(AP2, alpha)
    g = p.lift_to_drag
    cos2 = g**2 / (1 + g**2)                # the apparent wind's angle to the tether
    c_dt = tether.tether_drag_coefficient(length, AP2.tether.diameter,
                                          AP2.tether.drag_coefficient, AP2.aircraft.wing_area,
                                          cos2)
    assert g == pytest.approx(lift / (drag + c_dt), rel=1e-8)     # the fixed point's own error
    # by hand: C_DN d l cos^2 / (4 S), 600 m of 2.5 mm tether on 3 m^2: more than the wing's drag
    assert c_dt == pytest.approx(AP2.tether.drag_coefficient * 0.0025 * 600.0 * cos2 / 12.0)
    assert c_dt > drag
    assert g < phase(NO_TETHER_DRAG, 10.0, alpha, elevation, length, 3.0).lift_to_drag
    # tension from the resultant coefficient and the airspeed
    assert p.tension == pytest.approx(0.5 * AP2.site.air_density * AP2.aircraft.wing_area
                                      * math.hypot(lift, drag + c_dt) * p.airspeed**2, rel=1e-9)


def test_no_cycle_above_the_proved_wind_limit_and_the_reel_in_faces_it_below():
    limit = highest_feasible_wind_speed(AP2)               # 21.33 m/s
    above = optimal_cycle(AP2, limit + 0.1)
    assert not above.feasible and "no periodic cycle exists" in above.reason
    below = optimal_cycle(AP2, 20.5)
    assert below.feasible
    # a closed path faces at least the wind: reeling in, the airspeed is at least w(h)
    assert below.reel_in.airspeed >= below.reel_in.wind_speed
    assert closure_margin(below.reel_in, below.elevation) >= -1e-6
    assert below.reel_in.airspeed <= AP2.envelope.airspeed_max * (1 + 1e-6)


def test_an_optimum_keeps_the_envelope_and_is_deterministic():
    env = AP2.envelope
    c = optimal_cycle(AP2, 7.0)
    assert c == optimal_cycle(AP2, 7.0)
    assert c.altitude >= env.altitude_min * (1 - 1e-6)
    for p in (c.reel_out, c.reel_in):
        assert env.tension_min * (1 - 1e-6) <= p.tension <= env.tension_max * (1 + 1e-6)
        assert env.airspeed_min * (1 - 1e-6) <= p.airspeed <= env.airspeed_max * (1 + 1e-6)
        assert env.alpha_min <= p.alpha <= env.alpha_max
    assert c.reel_out.reel_speed > 0 > c.reel_in.reel_speed
    assert c.average_power == pytest.approx(cycle_power(c.reel_out, c.reel_in))
    assert 0.0 < c.reel_out_fraction < 1.0


def test_the_optimal_control_curve_lies_below_the_quasi_steady_one_by_its_measured_ratio():
    # The quasi-steady model has no gravity, inertia or transitions: it overestimates, most at
    # low wind where the weight matters (measured 2026-12-16 against the record of the ap2
    # curve: OCP / QSM 0.53 at 3 m/s, 0.77 at 5, 0.81 to 0.84 from 7 to 17.5, 0.94 at 19)
    with RECORD.open() as f:
        ocp = {float(r["wind_speed_reference_m_s"]): float(r["average_power_electrical_W"])
               for r in csv.DictReader(f) if r["status"] == "verified"}
    speeds = [3.0, 5.0, 7.0, 10.0]
    ratios = {c.wind_speed_reference: ocp[c.wind_speed_reference] / c.average_power
              for c in optimal_curve(AP2, speeds)}
    assert 0.50 <= ratios[3.0] <= 0.56
    assert 0.74 <= ratios[5.0] <= 0.80
    assert 0.80 <= ratios[7.0] <= 0.86 and 0.80 <= ratios[10.0] <= 0.86


def test_the_curve_continues_one_family_where_a_lone_optimum_may_fall_short():
    # at 14.5 m/s the grid's best points alone led to an optimum of 9.82 kW (measured
    # 2026-12-16); continued from 14 m/s, the curve keeps the 12.25 kW plateau
    continued = optimal_curve(AP2, [14.0, 14.5])[1]
    assert continued.average_power == pytest.approx(12251, rel=2e-3)
    assert continued.average_power >= optimal_cycle(AP2, 14.5).average_power


def test_assess_with_the_quasi_steady_model_writes_a_labelled_curve_and_its_yield(tmp_path, capsys):
    import json

    from awesopt.cli import main

    out = tmp_path / "qsm"
    code = main(["assess", "--model", "quasi-steady", "--wind-speeds", "4", "6", "1",
                 "--wind-class", "1A", "--out", str(out)])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "not verified cycles" in printed.err and "quasi-steady: net power from 4 m/s" in printed.out
    rows = list(csv.DictReader((out / "power_curve_quasi_steady.csv").open()))
    assert [r["model"] for r in rows] == ["quasi-steady"] * 3
    assert [r["status"] for r in rows] == ["estimated"] * 3
    powers = [float(r["average_power_electrical_W"]) for r in rows]
    assert powers == pytest.approx([c.average_power for c in optimal_curve(AP2, [4.0, 5.0, 6.0])])
    summary = json.loads((out / "summary_quasi_steady.json").read_text())
    assert summary["model"] == "quasi-steady" and "not verified" in summary["note"]
    # no optimal-control output is written or claimed
    assert not (out / "power_curve.csv").exists() and not (out / "points").exists()
    # the same AEP from the written curve by the aep command (an independent route), which says
    # what the curve is
    code = main(["aep", "--power-curve", str(out / "power_curve_quasi_steady.csv"),
                 "--wind-class", "1A"])
    printed = capsys.readouterr()
    assert "warning:" in printed.err and "a quasi-steady estimate" in printed.err
    aep_line = [ln for ln in printed.out.splitlines() if ln.startswith("IEC class I")]
    mwh = summary["wind_resources"][0]["annual_energy_MWh"]
    assert code == 0 and f"{mwh:10.2f}" in aep_line[0]
