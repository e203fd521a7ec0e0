"""One registry of quantities: name -> SI unit and description, read by tables, plots and the CLI
(the model's variables come from :mod:`awesopt.model.variables`), and the energy units of the outputs."""

from __future__ import annotations

from awesopt.model.variables import GROUPS, Quantity

#: Energy units of the outputs [J].
KWH = 3.6e6
MWH = 3.6e9


QUANTITIES: dict[str, Quantity] = {
    # time
    "time": Quantity("s", "time"),
    "period": Quantity("s", "cycle period"),
    "build_time": Quantity("s", "wall time spent building the solver"),
    "solve_time": Quantity("s", "wall time spent solving"),
    # the model's variables (awesopt.model.variables)
    **{v.name: Quantity(v.unit, v.description) for group in GROUPS.values()
       for v in group.variables},
    # assessment
    "average_power_electrical": Quantity("W", "cycle-average electrical power"),
    "average_power_mechanical": Quantity("W", "cycle-average mechanical power"),
    "other_family_power": Quantity("W", "cycle-average electrical power of the best optimum of "
                                   "another family at the same wind speed"),
    "anchor": Quantity("m/s", "reference wind speed of the anchor where the family search found "
                       "an optimum"),
    "energy_per_cycle": Quantity("J", "electrical energy per cycle"),
    "reel_out_power": Quantity("W", "average electrical power while reeling out"),
    "reel_in_power": Quantity("W", "average electrical power while reeling in"),
    "reel_out_time": Quantity("s", "time spent reeling out per cycle"),
    "reel_in_time": Quantity("s", "time spent reeling in per cycle"),
    "tension_max": Quantity("N", "maximum tether tension over the cycle"),
    "tether_length_min": Quantity("m", "minimum tether length over the cycle"),
    "tether_length_max": Quantity("m", "maximum tether length over the cycle"),
    "altitude_min": Quantity("m", "minimum altitude over the cycle"),
    "altitude_max": Quantity("m", "maximum altitude over the cycle"),
    # the power curve and the energy yield (awesopt.curve.power_curve, awesopt.energy)
    "cut_in_wind_speed": Quantity("m/s", "lowest wind speed of the curve with positive power"),
    "rated_power": Quantity("W", "rated (maximum) power of the curve"),
    "rated_wind_speed": Quantity("m/s", "wind speed where 99 % of the rated power is first "
                                 "reached"),
    "cut_out_wind_speed": Quantity("m/s", "highest wind speed of the curve with power"),
    "interpolated_gaps": Quantity("m/s", "wind speeds inside the curve without a verified point"),
    "mean_wind_speed": Quantity("m/s", "mean wind speed of a wind resource"),
    "annual_energy": Quantity("J", "annual energy production"),
    "interpolation_error": Quantity("J", "estimated error of the AEP from reading the power "
                                    "curve between its points"),
    "asked_wind_speeds": Quantity("m/s", "the grid a sweep was given (an adaptive one adds "
                                  "midpoints to it)"),
    "weibull_scale": Quantity("m/s", "Weibull scale parameter A"),
    "bin_edges": Quantity("m/s", "edges of the wind-speed bins of a histogram"),
    # derived angles of a trajectory (awesopt.cycle.result.flight_angles)
    "elevation": Quantity("rad", "elevation of the aircraft seen from the ground station"),
    "azimuth": Quantity("rad", "azimuth of the aircraft from downwind, positive east"),
    "roll": Quantity("rad", "roll angle (ZYX Euler angles of the body in the earth frame)"),
    "pitch": Quantity("rad", "pitch angle (ZYX Euler angles of the body in the earth frame)"),
    "yaw": Quantity("rad", "yaw angle from north (ZYX Euler angles of the body in the earth "
                    "frame)"),
}


def column_name(name: str) -> str:
    """Column or key name with its SI unit, e.g. ``tension`` -> ``tension_N``.

    Parameters
    ----------
    name : str
        A quantity of :data:`QUANTITIES`.
    """
    tag = QUANTITIES[name].unit_tag
    return f"{name}_{tag}" if tag else name
