"""One registry of quantities: name -> SI unit and description, read by tables, plots and the CLI."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Quantity:
    """A named physical quantity.

    Parameters
    ----------
    unit : str
        SI unit as written in labels, e.g. ``"m/s"``; ``"-"`` for dimensionless.
    description : str
        Human-readable description.
    """

    unit: str
    description: str

    @property
    def unit_tag(self) -> str:
        """The unit as a column-name suffix: ``m/s`` -> ``m_s``, ``-`` -> ``""``."""
        if self.unit == "-":
            return ""
        return (self.unit.replace("/", "_").replace("^", "").replace(" ", "")
                .replace("(", "").replace(")", ""))


QUANTITIES: dict[str, Quantity] = {
    # time
    "time": Quantity("s", "time"),
    "period": Quantity("s", "cycle period"),
    # states
    "p_x": Quantity("m", "position north"),
    "p_y": Quantity("m", "position east"),
    "p_z": Quantity("m", "position down"),
    "v_x": Quantity("m/s", "velocity north"),
    "v_y": Quantity("m/s", "velocity east"),
    "v_z": Quantity("m/s", "velocity down"),
    **{f"R_{i}{j}": Quantity("-", f"rotation matrix entry ({i},{j}): body axis {j} in earth frame")
       for i in (1, 2, 3) for j in (1, 2, 3)},
    "omega_x": Quantity("rad/s", "body roll rate p"),
    "omega_y": Quantity("rad/s", "body pitch rate q"),
    "omega_z": Quantity("rad/s", "body yaw rate r"),
    "tether_length": Quantity("m", "tether length l"),
    "reel_speed": Quantity("m/s", "reel speed dl/dt (positive reeling out)"),
    "reel_acceleration": Quantity("m/s^2", "reel acceleration d2l/dt2"),
    "aileron": Quantity("rad", "aileron deflection (positive: right trailing edge up)"),
    "elevator": Quantity("rad", "elevator deflection (positive: trailing edge down)"),
    "rudder": Quantity("rad", "rudder deflection (positive: trailing edge left)"),
    # algebraic state
    "lambda": Quantity("N/m", "tether force per unit length, F_t = -lambda p"),
    # controls
    "aileron_rate": Quantity("rad/s", "aileron deflection rate"),
    "elevator_rate": Quantity("rad/s", "elevator deflection rate"),
    "rudder_rate": Quantity("rad/s", "rudder deflection rate"),
    "reel_jerk": Quantity("m/s^3", "reel jerk d3l/dt3"),
    # outputs
    "tension": Quantity("N", "tether tension at the aircraft"),
    "airspeed": Quantity("m/s", "true airspeed"),
    "alpha": Quantity("rad", "angle of attack"),
    "beta": Quantity("rad", "angle of side slip"),
    "altitude": Quantity("m", "altitude above the ground station"),
    "speed": Quantity("m/s", "ground speed |v|"),
    "wind_speed": Quantity("m/s", "wind speed at the aircraft"),
    "lift_coefficient": Quantity("-", "lift coefficient C_L"),
    "drag_coefficient": Quantity("-", "wing drag coefficient C_D (without tether)"),
    "tether_drag_coefficient": Quantity("-", "equivalent tether drag coefficient C_Dt (eq. 19)"),
    "power_mechanical": Quantity("W", "mechanical power at the drum, T dl/dt"),
    "power_electrical": Quantity("W", "electrical power to the grid"),
    "tether_constraint": Quantity("m^2", "tether constraint c = (p.p - l^2)/2"),
    # assessment
    "wind_speed_reference": Quantity("m/s", "wind speed at the reference height"),
    "average_power_electrical": Quantity("W", "cycle-average electrical power"),
    "average_power_mechanical": Quantity("W", "cycle-average mechanical power"),
    "other_family_power": Quantity("W", "cycle-average electrical power of the best optimum of "
                                   "another family at the same wind speed"),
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
