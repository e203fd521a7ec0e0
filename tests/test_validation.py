"""The validation against a measured flight: its pieces against closed forms and against a
flight the model itself flew (where the implied loads must equal the model's and the prediction
must fly the same path), the real AP2 cycle's checks recomputed here from the raw file, and bad
files refused in one line."""

from __future__ import annotations

import json
from dataclasses import replace as dc_replace
from pathlib import Path

import numpy as np
import pytest
from command import one_line, run
from scipy.integrate import solve_ivp
from scipy.io import loadmat, savemat

from awesopt.config import load_preset, replace
from awesopt.cycle.seeds import shipped_seeds
from awesopt.errors import DataError, InputError
from awesopt.model.dynamics import TetheredAircraft
from awesopt.model.variables import STATES
from awesopt.validation import checks, forces, optimum, prediction
from awesopt.validation import flight as fl
from awesopt.validation.validate import check_aircraft, validate

FLIGHT = Path(__file__).parent / "data" / "ap2-flightdata" / "validationDataFC114_1_v2_pc.mat"
WIND = 12.0


# ----------------------------------------------------------------------------------------------
# Closed forms
# ----------------------------------------------------------------------------------------------

def test_winch_delay_is_found_between_samples():
    t = np.arange(0.0, 60.0, 0.02)
    radial = 8 * np.sin(2 * np.pi * t / 45.0) + 2 * np.sin(2 * np.pi * t / 7.0)
    delay = 4.313                                     # the reel speed is 4.313 s late
    reel = np.interp(t - delay, t, radial)
    found = fl.winch_delay(t, radial, reel)
    assert found.seconds == pytest.approx(delay, abs=0.005)
    assert found.rms_after < 0.05 < found.rms_before


def test_euler_rotation_by_hand():
    # yaw 90 deg: the nose (body x) points east, the right wing south
    R = checks.euler_rotation(np.array([0.0]), np.array([0.0]), np.array([np.pi / 2]))[:, :, 0]
    assert R[:, 0] == pytest.approx([0, 1, 0], abs=1e-12)
    assert R[:, 1] == pytest.approx([-1, 0, 0], abs=1e-12)
    # pitch 30 deg nose up: body x has a negative down component
    R = checks.euler_rotation(np.array([0.0]), np.array([np.pi / 6]), np.array([0.0]))[:, :, 0]
    assert R[:, 0] == pytest.approx([np.cos(np.pi / 6), 0, -0.5], abs=1e-12)


def test_fitted_shear_recovers_a_power_law():
    h = np.linspace(150, 220, 300)
    exponent, error = optimum.fitted_shear(h, 9.0 * (h / 200.0) ** 0.2)
    assert exponent == pytest.approx(0.2, abs=1e-9) and error < 1e-6


def test_flight_wind_scales_the_log_law_to_the_flight():
    cfg = load_preset("ap2")
    f = _synthetic_flight(cfg)[1]
    f = dc_replace(f, wind=np.vstack([np.full(f.samples, -3.0), np.full(f.samples, 4.0),
                                      np.zeros(f.samples)]))
    w = optimum.flight_wind(cfg, f)
    h = float(np.mean(f.altitude))
    assert w.speed == pytest.approx(5.0)
    assert np.degrees(w.azimuth) == pytest.approx(180 - np.degrees(np.arctan(4 / 3)))
    # log law, z0 = 0.1 m, 10 m reference: w(h) = w_ref ln(h/z0)/ln(10/z0); local exponent 1/ln(h/z0)
    assert w.reference_speed == pytest.approx(5.0 * np.log(100) / np.log(h / 0.1), rel=1e-9)
    assert w.model_exponent == pytest.approx(1 / np.log(h / 0.1), rel=1e-3)


# ----------------------------------------------------------------------------------------------
# A flight the model flew
# ----------------------------------------------------------------------------------------------

def _synthetic_flight(cfg, seconds=3.0):
    """The model's own flight: from a shipped optimum's state at 10 m/s, the deflections and
    the reel acceleration held, in a uniform wind of WIND m/s along x, sampled at 50 Hz."""
    uniform = replace(cfg, site={"wind_profile": "power", "shear_exponent": 0.0})
    model = TetheredAircraft(uniform.system)
    seed = shipped_seeds(cfg).neighbours(10.0)[0]
    x0 = np.array([seed.states[name][0] for name in STATES])
    x0[STATES.index("reel_acceleration")] = 0.3
    ode = model.ode
    t = np.arange(0.0, seconds + 1e-9, 0.02)
    sol = solve_ivp(lambda _, x: np.asarray(ode(x, np.zeros(4), WIND)).ravel(), (0, t[-1]), x0,
                    t_eval=t, rtol=1e-11, atol=1e-11, method="DOP853")
    x = sol.y
    lam = np.array([float(model.algebraic_solution(x[:, k], np.zeros(4), WIND))
                    for k in range(t.size)])
    length = x[STATES.index("tether_length")]
    R = np.stack([x[STATES.block("attitude"), k].reshape(3, 3) for k in range(t.size)], axis=2)
    n = t.size
    flight = fl.Flight(
        time=t, position=x[STATES.block("position")], velocity=x[STATES.block("velocity")],
        attitude=R, body_rates=x[STATES.block("body_rates")],
        deflections=x[STATES.block("deflections")],
        wind=np.vstack([np.full(n, WIND), np.zeros(n), np.zeros(n)]), tension=lam * length,
        reel_speed=x[STATES.index("reel_speed")], airspeed=np.zeros(n), alpha=np.zeros(n),
        beta=np.zeros(n), euler=np.zeros((3, n)), velocity_body=np.zeros((3, n)),
        average_power=0.0, delay=fl.Delay(0.0, 0.0, 0.0, 1.0, 1.0), duration=float(t[-1]),
        file_checks=(), source="model")
    return uniform, flight


@pytest.fixture(scope="module")
def model_flight():
    return _synthetic_flight(load_preset("ap2"))


def test_on_the_models_own_flight_the_implied_loads_are_the_models(model_flight):
    cfg, f = model_flight
    model, implied = forces.model_loads(cfg, f), forces.implied_loads(cfg, f)
    inner = slice(15, -15)                     # the derivatives' window reaches the ends
    for a, b in ((model.force, implied.force), (model.moment, implied.moment)):
        scale = np.max(np.abs(b[:, inner]))
        assert np.max(np.abs(a - b)[:, inner]) < 4e-3 * scale      # a sign or frame: 100 %
    assert np.max(np.abs(model.tension - f.tension)[inner]) < 2e-3 * np.max(f.tension)
    # and a refit finds nothing to change
    residual = forces.coefficient_residuals(cfg, f, implied)[:, inner]
    assert np.sqrt(np.mean(residual**2)) < 1e-3


def test_on_the_models_own_flight_the_prediction_flies_the_same_path(model_flight):
    cfg, f = model_flight
    p = prediction.predict(cfg, f, horizon=2.0, spacing=0.5)
    assert p.starts.tolist() == [0.0, 0.5, 1.0]          # the last window ends at 3 s
    # the Runge-Kutta route against DOP853 at 1e-11: millimetres after 2 s; the baseline metres
    assert np.max(p.position) < 5e-3
    assert np.max(p.attitude) < 0.01
    assert np.max(p.airspeed) < 5e-3
    assert np.median(p.baseline_position[:, -1]) > 0.5


def _inner(f, k=15):
    """The flight without ``k`` samples at each end (where the derivatives' window is cut)."""
    arrays = ("time", "position", "velocity", "attitude", "body_rates", "deflections", "wind",
              "tension", "reel_speed", "airspeed", "alpha", "beta", "euler", "velocity_body")
    return dc_replace(f, **{a: getattr(f, a)[..., k:-k] for a in arrays})


def test_the_refit_recovers_a_changed_coefficient(model_flight):
    """The model's own flight against a model whose C_L0 is 0.1 lower: the refit puts it back
    and leaves nothing else of the force to fit."""
    cfg, f = model_flight
    lift = cfg.system.aerodynamics.lift_coefficients
    wrong = replace(cfg, aerodynamics={"lift_coefficients": [lift[0] - 0.1, *lift[1:]]})
    implied = forces.implied_loads(cfg, f)
    inner = _inner(f)
    fits = forces.refit(wrong, inner, _inner_loads(implied))
    force = next(fit for fit in fits if fit.group == "force")
    path = "aerodynamics.lift_coefficients[0]"
    assert list(force.changes)[0] == path
    assert force.changes[path] == pytest.approx((lift[0] - 0.1, lift[0]), abs=2e-3)
    assert force.rms_after < 0.05 * force.rms_before
    fixed = forces.refitted_configuration(wrong, fits)
    assert fixed.name.endswith("-refit-flight")
    assert fixed.system.aerodynamics.lift_coefficients[0] == pytest.approx(lift[0], abs=2e-3)


def _inner_loads(loads, k=15):
    return forces.Loads(*(getattr(loads, a)[..., k:-k] for a in (
        "force", "moment", "tension", "pressure_area")))


# ----------------------------------------------------------------------------------------------
# The AP2's flight
# ----------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def raw():
    data = loadmat(FLIGHT, squeeze_me=True, struct_as_record=False)["validationData"]
    return data.controls, data.response


@pytest.fixture(scope="module")
def ap2_validation():
    return validate(FLIGHT, load_preset("ap2"), solve_optimum=False)


def _metric(v, start):
    return next(m for m in v.metrics if m.name.startswith(start))


def test_every_data_check_passes_on_the_ap2_flight(ap2_validation):
    assert ap2_validation.failed_checks() == []
    assert sum(m.section == "data" and m.passed is True for m in ap2_validation.metrics) == 18


def test_the_power_identity_is_recomputed_from_the_file(ap2_validation, raw):
    _, r = raw
    t = raw[0].times
    mean = np.trapezoid(r.tetherTension * r.tetherSpeed, t) / (t[-1] - t[0])
    assert _metric(ap2_validation, "mean tension x tether speed").value == pytest.approx(mean)
    assert mean == pytest.approx(r.averagePower[-1], rel=0.005)       # about 4.93 kW
    assert 4900 < mean < 4950


def test_the_winch_delay_is_the_datas(ap2_validation, raw):
    """An independent route: the lag of greatest correlation between the finite-difference
    d|p|/dt and the reel speed, to a sample."""
    c, r = raw
    radial = np.gradient(np.linalg.norm(r.p, axis=0), c.times)
    lags = np.arange(150, 300)
    corr = [np.corrcoef(radial[:-k], r.tetherSpeed[k:])[0, 1] for k in lags]
    found = lags[int(np.argmax(corr))] * 0.02
    delay = ap2_validation.flight.delay.seconds
    assert delay == pytest.approx(found, abs=0.1)
    assert 4.0 < delay < 4.6
    assert ap2_validation.flight.samples == r.tetherSpeed.size - round(delay / 0.02)


def test_the_tension_figures_are_the_datas(ap2_validation):
    v = ap2_validation
    ratio = np.mean(v.model.tension) / np.mean(v.flight.tension)
    assert _metric(v, "tension: mean of the model").value == pytest.approx(ratio)
    # the model's force balance follows the measured tension (correlation), below it in mean
    assert _metric(v, "tension: correlation").value > 0.9
    assert 0.6 < ratio < 1.0


def test_the_envelope_rows_name_what_the_flight_leaves(ap2_validation):
    v = ap2_validation
    reel = _metric(v, "reel speed: share")
    inside = np.mean((v.flight.reel_speed >= -9.5) & (v.flight.reel_speed <= 9.5))
    assert reel.value == pytest.approx(1 - inside) and reel.passed is False   # reels in at 11 m/s
    assert _metric(v, "tether length: share").passed is True


@pytest.mark.slow
def test_validate_command_writes_every_output(tmp_path, capsys):
    out = tmp_path / "validation"
    code, printed, err = run(capsys, "validate", FLIGHT, "--out", out)
    assert code in (0, None), err
    assert "ok  data       power identity" in printed
    for name in ("validation.csv", "validation.json", "validation.html", "refit.toml",
                 "config.toml", "manifest.json", "validation_paths.png"):
        assert (out / name).stat().st_size > 0, name
    record = json.loads((out / "validation.json").read_text())
    assert record["optimum"]["status"] == "verified"
    assert record["failed_checks"] == []
    power = next(m for m in record["metrics"] if m["name"].startswith("mean mechanical power"))
    assert power["value"] > 1.0                  # the optimum gains over the flown cycle
    page = (out / "validation.html").read_text()
    assert "src=\"http" not in page and "data:image/png;base64," in page   # opens offline
    assert (out / record["optimum"]["cycle"]).is_file()
    refit = (out / "refit.toml").read_text()
    assert 'name = "ap2-refit-flight"' in refit


# ----------------------------------------------------------------------------------------------
# Bad inputs
# ----------------------------------------------------------------------------------------------

def _write_flight(path, n=600, rate=50.0, drop=None, nan=None):
    t = np.arange(n) / rate
    groups = {
        "controls": {"times": t, "aileron": np.zeros(n), "elevator": np.zeros(n),
                     "rudder": np.zeros(n), "wind": np.zeros((3, n))},
        "response": {name: np.zeros((*shape, n)) for name, shape in fl.FIELDS["response"].items()},
    }
    groups["response"]["p"][0] = 400.0
    if nan:
        groups[nan[0]][nan[1]][..., 7] = np.nan
    if drop:
        del groups[drop]
    savemat(path, {"validationData": groups})
    return path


@pytest.mark.parametrize("kwargs, message", [
    ({"drop": "response"}, "validationData has no group 'response'"),
    ({"nan": ("response", "tetherTension")}, "response.tetherTension has 1 NaN"),
    ({"n": 10}, "a cycle of 10 samples"),
    ({"rate": 100.0}, "sampled at 100 Hz"),
])
def test_bad_flight_files_get_one_line(tmp_path, kwargs, message):
    path = _write_flight(tmp_path / "bad.mat", **kwargs)
    with pytest.raises(DataError, match=message) as caught:
        fl.read_raw(path)
    assert "\n" not in str(caught.value)


def test_not_a_flight_file(tmp_path):
    other = tmp_path / "other.mat"
    savemat(other, {"x": np.ones(3)})
    with pytest.raises(DataError, match="no 'validationData' struct .*variables: x"):
        fl.read_raw(other)
    text = tmp_path / "text.mat"
    text.write_text("not a mat file")
    with pytest.raises(DataError, match="not a MATLAB MAT file"):
        fl.read_raw(text)
    huge = tmp_path / "huge.mat"
    with open(huge, "wb") as fh:
        fh.truncate(65 << 20)                  # sparse: 65 MiB, over the limit, never read
    with pytest.raises(DataError, match="more than the 64 MiB"):
        fl.read_raw(huge)


def test_another_aircraft_is_refused():
    cfg = load_preset("ap2")
    heavier = replace(cfg, aircraft={"mass": 80.0})
    with pytest.raises(InputError, match="the flight is the AP2's .* 80.0 kg"):
        check_aircraft(heavier)
    check_aircraft(load_preset("ap2-malz2019"))


def test_a_bad_flight_on_the_command_line_is_one_line_before_any_work(tmp_path, capsys):
    path = _write_flight(tmp_path / "short.mat", n=10)
    code, _, err = run(capsys, "validate", path, "--out", tmp_path / "out")
    assert code == 2
    assert "a cycle of 10 samples" in one_line(err)


def test_the_turn_brings_the_winds_azimuth_to_north():
    east = fl.turn_matrix(np.pi / 2) @ np.array([0.0, 5.0, -1.0])
    assert east == pytest.approx([5.0, 0.0, -1.0], abs=1e-12)     # the vertical unchanged
    south_east = fl.turn_matrix(np.radians(135)) @ np.array([-1.0, 1.0, 0.0])
    assert south_east == pytest.approx([np.sqrt(2), 0.0, 0.0], abs=1e-12)
