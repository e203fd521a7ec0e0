"""The model's aerodynamic force and moment along a measured trajectory, against those that the
measured motion implies, and the tension of the model's force balance against the measured one.

Along the flight (:class:`~awesopt.validation.flight.Flight`, on one clock), with the
configuration's model (:func:`awesopt.model.aerodynamics.forces_and_moments`, the tether drag of
eq. 19 included, as in the DAE):

- the **implied** aerodynamic force is what Newton's law leaves once the weight and the measured
  tension are taken out: F = m dv/dt - W e_z + T p/|p| (earth axes, north-east-down; W the
  aircraft's weight, with half the tether's where the configuration counts it); the implied
  moment is J dw/dt + w x J w (body axes);
- the **model's** force and moment are those of the measured airspeed, angle of attack, side
  slip (from v, R and the wind estimate), body rates and deflections;
- the model's tension is the one its force balance implies along the tether:
  T = (F_model + W e_z - m dv/dt) . p/|p|.

Each is compared per body axis (bias model minus implied, RMS, correlation). The coefficients
that carry the difference are found by a least-squares refit (:func:`refit`): the model is
linear in each of its coefficients, so each coefficient's effect along the flight is a column
of a linear problem, and the few that reduce the residual most are chosen one at a time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from awesopt.config import Configuration, replace, to_dict
from awesopt.model import aerodynamics, atmosphere
from awesopt.model import tether as tether_model
from awesopt.validation.flight import Flight, overlap
from awesopt.validation.metric import Metric

AXES = ("x", "y", "z")
MOMENTS = ("roll", "pitch", "yaw")


@dataclass(frozen=True)
class Loads:
    """Forces [N] and moments [N m] along a flight, body axes, (3, n) each, with the tension
    [N] (n,) and the dynamic pressure times wing area [N] (n,)."""

    force: np.ndarray
    moment: np.ndarray
    tension: np.ndarray
    pressure_area: np.ndarray


def _weight(configuration: Configuration, flight: Flight) -> np.ndarray:
    """The downward weight at the aircraft [N] (n,)."""
    s = configuration.system
    weight = s.aircraft.mass * s.site.gravity + 0.0 * flight.time
    if s.tether.include_weight:
        weight = weight + tether_model.tether_weight_at_aircraft(
            flight.tether_length, s.tether.linear_density, s.site.gravity)
    return weight


def _body(attitude, vector):
    return np.einsum("jik,jk->ik", attitude, vector)


def _inertia(configuration: Configuration) -> np.ndarray:
    return np.array(configuration.system.aircraft.inertia)


def measured_air_velocity(flight: Flight) -> np.ndarray:
    """The body-axis air velocity (3, n) [m/s] of the air data: the measured airspeed, angle of
    attack and side slip (u = V cos alpha cos beta, v = V sin beta, w = V sin alpha cos beta)."""
    V, a, b = flight.airspeed, flight.alpha, flight.beta
    return np.vstack([V * np.cos(a) * np.cos(b), V * np.sin(b), V * np.sin(a) * np.cos(b)])


def model_loads(configuration: Configuration, flight: Flight, aero=None,
                air_velocity_body=None) -> Loads:
    """The model's force and moment (body axes) from the measured flight, and the tension its
    force balance implies; ``aero`` replaces the configuration's aerodynamics (a refit),
    ``air_velocity_body`` (3, n) the one from v, R and the wind estimate (for example the air
    data's, :func:`measured_air_velocity`)."""
    s = configuration.system
    aero = aero if aero is not None else s.aerodynamics
    va = flight.air_velocity_body if air_velocity_body is None else air_velocity_body
    air_earth = np.einsum("ijk,jk->ik", flight.attitude, va)
    rho = atmosphere.density(s.site, flight.altitude)
    cos2 = tether_model.cos2_from_vectors(air_earth, flight.position)
    c_dt = tether_model.tether_drag_coefficient(flight.tether_length, s.tether.diameter,
                                                s.tether.drag_coefficient, s.aircraft.wing_area,
                                                cos2)
    force, moment = aerodynamics.forces_and_moments(aero, s.aircraft, rho, tuple(va),
                                                    tuple(flight.body_rates),
                                                    tuple(flight.deflections), c_dt)
    force, moment = np.array(force), np.array(moment)
    force_earth = np.einsum("ijk,jk->ik", flight.attitude, force)
    unit = flight.position / flight.tether_length
    balance = force_earth - s.aircraft.mass * flight.acceleration
    balance[2] += _weight(configuration, flight)
    tension = np.einsum("ik,ik->k", balance, unit)
    pressure = 0.5 * rho * np.sum(va**2, axis=0) * s.aircraft.wing_area
    return Loads(force, moment, tension, pressure)


def implied_loads(configuration: Configuration, flight: Flight) -> Loads:
    """The force and moment (body axes) that the measured motion and tension imply."""
    s = configuration.system
    unit = flight.position / flight.tether_length
    force_earth = s.aircraft.mass * flight.acceleration + flight.tension * unit
    force_earth[2] -= _weight(configuration, flight)
    J = _inertia(configuration)
    w = flight.body_rates
    moment = J @ flight.derivative(w) + np.cross(w.T, (J @ w).T).T
    rho = atmosphere.density(s.site, flight.altitude)
    pressure = 0.5 * rho * np.sum(flight.air_velocity_body**2, axis=0) * s.aircraft.wing_area
    return Loads(_body(flight.attitude, force_earth), moment, flight.tension, pressure)


def _stats(model, implied) -> tuple[float, float, float]:
    """Bias (model minus implied), RMS of the difference, correlation."""
    diff = model - implied
    return (float(np.mean(diff)), float(np.sqrt(np.mean(diff**2))),
            float(np.corrcoef(model, implied)[0, 1]))


def residual_delay(time, model_tension, measured_tension, max_delay: float = 2.0) -> float:
    """The delay [s] of the measured tension behind the model's that minimises their RMS
    difference, to a sample (0 where the winch's delay, found from the reel speed, holds for
    the tension too)."""
    dt = float(np.median(np.diff(time)))
    lags = np.arange(-int(max_delay / dt), int(max_delay / dt) + 1)

    def rms(lag):
        a, b = overlap(model_tension, measured_tension, lag)
        return float(np.mean((a - b) ** 2))

    return float(lags[int(np.argmin([rms(k) for k in lags]))] * dt)


def force_metrics(configuration: Configuration, flight: Flight, model: Loads,
                  implied: Loads) -> list[Metric]:
    """Per body axis: bias, RMS and correlation of force and moment; the tension's, overall
    and by angle of attack in the reel-out."""
    rows = []
    for i, axis in enumerate(AXES):
        bias, rms, corr = _stats(model.force[i], implied.force[i])
        spread = float(np.std(implied.force[i]))
        rows += [Metric("forces", f"force {axis}: bias, model minus implied", bias, "N",
                        note=f"body axis {axis}; the implied force's spread {spread:.0f} N"),
                 Metric("forces", f"force {axis}: RMS difference", rms, "N"),
                 Metric("forces", f"force {axis}: correlation", corr, "-")]
    for i, axis in enumerate(MOMENTS):
        bias, rms, corr = _stats(model.moment[i], implied.moment[i])
        rows += [Metric("forces", f"moment {axis}: bias, model minus implied", bias, "N m",
                        note=f"the implied moment's spread {float(np.std(implied.moment[i])):.0f} "
                             "N m"),
                 Metric("forces", f"moment {axis}: RMS difference", rms, "N m"),
                 Metric("forces", f"moment {axis}: correlation", corr, "-")]
    bias, rms, corr = _stats(model.tension, flight.tension)
    rows += [Metric("forces", "tension: bias, model minus measured", bias, "N",
                    note=f"measured mean {float(np.mean(flight.tension)):.0f} N"),
             Metric("forces", "tension: RMS difference", rms, "N"),
             Metric("forces", "tension: correlation", corr, "-"),
             Metric("forces", "tension: mean of the model over the measured's",
                    float(np.mean(model.tension) / np.mean(flight.tension)), "-"),
             Metric("forces", "tension's delay behind the model's, beyond the winch's",
                    residual_delay(flight.time, model.tension, flight.tension), "s",
                    note="the lag of least RMS difference, searched over +-2 s after the "
                         "winch's delay found from the reel speed; a weak minimum where the "
                         "model's force error dominates (the reel speed's delay is the one "
                         "applied)")]
    measured_power = float(np.mean(flight.tension * flight.reel_speed))
    rows.append(Metric("forces", "mechanical power: the model's tension x the measured reel "
                       "speed, over the measured", float(np.mean(model.tension
                                                                 * flight.reel_speed))
                       / measured_power, "-",
                       note=f"measured {measured_power:.0f} W over the record on one clock"))
    air_data = model_loads(configuration, flight, air_velocity_body=measured_air_velocity(flight))
    bias, rms, corr = _stats(air_data.tension, flight.tension)
    rows += [Metric("forces", "tension from the air data (measured airspeed, vane alpha, beta): "
                    "bias, model minus measured", bias, "N",
                    note=f"RMS {rms:.0f} N, correlation {corr:.3f}; the route from v, R and the "
                         "wind estimate above"),
             Metric("forces", "tension from the air data: mean of the model over the measured's",
                    float(np.mean(air_data.tension) / np.mean(flight.tension)), "-")]
    rows += tension_by_alpha(flight, model)
    return rows


#: Angle-of-attack bins of the tension's comparison [deg].
ALPHA_BINS = (-5.0, 0.0, 3.0, 6.0, 9.0, 12.0)


def tension_by_alpha(flight: Flight, model: Loads) -> list[Metric]:
    """The model's tension over the measured in the reel-out (reel speed > 0.5 m/s), by bins of
    the angle of attack from v, R and the wind (:data:`ALPHA_BINS`), where a bin has 1 s of
    data."""
    va = flight.air_velocity_body
    alpha = np.degrees(np.arctan2(va[2], va[0]))
    out = flight.reel_speed > 0.5
    rows = []
    for low, high in zip(ALPHA_BINS[:-1], ALPHA_BINS[1:]):
        inside = out & (alpha >= low) & (alpha < high)
        if inside.sum() < 50:
            continue
        ratio = float(np.mean(model.tension[inside]) / np.mean(flight.tension[inside]))
        rows.append(Metric("forces", f"tension in the reel-out at alpha {low:g} to {high:g} deg: "
                           "model over measured", ratio, "-",
                           note=f"{int(inside.sum())} samples, measured mean "
                                f"{float(np.mean(flight.tension[inside])):.0f} N"))
    return rows


# ----------------------------------------------------------------------------------------------
# The refit
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Refit:
    """The coefficients that carry the model's error, refitted by least squares.

    Attributes
    ----------
    group : str
        ``force`` (the three body-axis force coefficients together) or a moment axis.
    changes : dict
        Coefficient path (``aerodynamics.lift_coefficients[0]``, ``aerodynamics.CZ.alpha[1]``)
        -> (preset value, refitted value) [-].
    rms_before, rms_after : float
        RMS of the coefficient residual, implied minus model [-].
    """

    group: str
    changes: dict
    rms_before: float
    rms_after: float


def _coefficient_paths(tree, prefix: str = "aerodynamics") -> list[tuple[str, tuple]]:
    """(path, keys) of every scalar coefficient of the aerodynamics' dictionary (a list entry
    by its index), the fit's alpha range left out."""
    paths = []
    for key, value in tree.items():
        if key in ("model", "alpha_fit_min", "alpha_fit_max"):
            continue
        if isinstance(value, dict):
            paths += [(p, (key, *k)) for p, k in _coefficient_paths(value, f"{prefix}.{key}")]
        elif isinstance(value, (list, tuple)):
            paths += [(f"{prefix}.{key}[{i}]", (key, i)) for i in range(len(value))]
        elif isinstance(value, (int, float)):
            paths.append((f"{prefix}.{key}", (key,)))
    return paths


def _with(tree: dict, keys: tuple, delta: float) -> dict:
    """A copy of ``tree`` with the coefficient at ``keys`` increased by ``delta``."""
    out = {k: (dict(v) if isinstance(v, dict) else (list(v) if isinstance(v, (list, tuple))
               else v)) for k, v in tree.items()}
    head, rest = keys[0], keys[1:]
    if rest and isinstance(out[head], dict):
        out[head] = _with(out[head], rest, delta)
    elif rest:
        out[head][rest[0]] = float(out[head][rest[0]]) + delta
    else:
        out[head] = float(out[head]) + delta
    return out


def _refittable(tree: dict, path: str, keys: tuple) -> bool:
    """A coefficient the refit may change: one the model has (not zero), and of a table entry
    k0 + k1 alpha + k2 alpha^2 its k0 only (the alpha terms of a table, and terms the model
    lacks, fit the noise of 50 s of data into unphysical values)."""
    table = len(keys) == 3 and isinstance(tree.get(keys[0]), dict)
    return _value(tree, keys) != 0.0 and (not table or keys[-1] == 0)


def _value(tree: dict, keys: tuple) -> float:
    node = tree
    for k in keys:
        node = node[k]
    return float(node)


def coefficient_residuals(configuration: Configuration, flight: Flight, implied: Loads,
                          aero=None) -> np.ndarray:
    """Implied minus model coefficients (6, n): C_X, C_Y, C_Z, C_l, C_m, C_n [-], the wing's
    (the tether drag taken out of the implied force)."""
    s = configuration.system
    model = model_loads(configuration, flight, aero)
    qs = implied.pressure_area
    b, c = s.aircraft.wing_span, s.aircraft.chord
    scale = np.vstack([qs, qs, qs, qs * b, qs * c, qs * b])
    return (np.vstack([implied.force, implied.moment])
            - np.vstack([model.force, model.moment])) / scale


def refit(configuration: Configuration, flight: Flight, implied: Loads,
          per_group: int = 3, least_gain: float = 0.05) -> list[Refit]:
    """The few coefficients that carry the model's error: for the force coefficients together and
    for each moment axis, up to ``per_group`` coefficients (:func:`_refittable`) chosen one at a
    time (the one that reduces the residual's sum of squares most, refitted with those before
    it), while each removes at least ``least_gain`` of what is left."""
    tree = to_dict(configuration)["aerodynamics"]
    base = coefficient_residuals(configuration, flight, implied)
    columns = {}
    for path, keys in _coefficient_paths(tree):
        changed = replace(configuration, aerodynamics=_with(tree, keys, 1.0))
        # the model is linear in each coefficient: its effect is the change of a unit step
        columns[path] = (base - coefficient_residuals(configuration, flight, implied,
                                                      changed.system.aerodynamics), keys)
    groups = {"force": slice(0, 3), "roll": slice(3, 4), "pitch": slice(4, 5),
              "yaw": slice(5, 6)}
    fits = []
    for group, rows in groups.items():
        target = base[rows].ravel()
        candidates = {p: col[rows].ravel() for p, (col, keys) in columns.items()
                      if np.any(np.abs(col[rows]) > 1e-12) and _refittable(tree, p, keys)}
        chosen: list[str] = []
        left = float(target @ target)
        solution = np.zeros(0)
        while len(chosen) < per_group:
            best = None
            for path, col in candidates.items():
                if path in chosen:
                    continue
                A = np.column_stack([candidates[p] for p in chosen] + [col])
                x, *_ = np.linalg.lstsq(A, target, rcond=None)
                rss = float(np.sum((target - A @ x) ** 2))
                if best is None or rss < best[0]:
                    best = (rss, path, x)
            if best is None or best[0] > (1.0 - least_gain) * left:
                break
            left, path, solution = best
            chosen.append(path)
        changes = {p: (_value(tree, columns[p][1]), _value(tree, columns[p][1]) + float(dx))
                   for p, dx in zip(chosen, solution)}
        fits.append(Refit(group, changes, float(np.sqrt(np.mean(target**2))),
                          float(np.sqrt(left / target.size))))
    return fits


def refitted_configuration(configuration: Configuration, fits: list[Refit]) -> Configuration:
    """``configuration`` with the refitted coefficients (named so, never a preset's name)."""
    tree = to_dict(configuration)["aerodynamics"]
    paths = dict(_coefficient_paths(tree))
    for fit in fits:
        for path, (old, new) in fit.changes.items():
            tree = _with(tree, paths[path], new - _value(tree, paths[path]))
    return replace(configuration, name=f"{configuration.name}-refit-flight",
                   description=(f"{configuration.name} with aerodynamic coefficients refitted to "
                                "a measured flight by awesopt validate (not a preset)"),
                   aerodynamics=tree)


def refit_metrics(fits: list[Refit], flight: Flight) -> list[Metric]:
    """A row per refitted group, and the range of angle of attack the refit holds over."""
    va = flight.air_velocity_body
    alpha = np.degrees(np.arctan2(va[2], va[0]))
    rows = [Metric("forces", "refit: highest angle of attack in the data", float(alpha.max()),
                   "deg", note=f"lowest {float(alpha.min()):.1f} deg; beyond these the refitted "
                               "coefficients are an extrapolation (an optimal cycle flies up to "
                               "the envelope's alpha_max)")]
    for fit in fits:
        rows.append(Metric("forces", f"{fit.group} coefficients: RMS residual before and after "
                           "the refit", fit.rms_after, "-",
                           note=f"from {fit.rms_before:.4f}; "
                                + ("; ".join(f"{p.removeprefix('aerodynamics.')} {a:+.4f} -> "
                                             f"{b:+.4f}" for p, (a, b) in fit.changes.items())
                                   or "no coefficient removes 5 % of it")))
    return rows
