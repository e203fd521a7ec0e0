"""The registry of quantities and the energy units (units.py)."""

from awesopt.model.units import KWH, MWH, QUANTITIES, column_name
from awesopt.model.variables import GROUPS


def test_energy_units():
    assert KWH == 3600.0 * 1000.0 and MWH == 1000.0 * KWH


def test_every_model_variable_is_a_quantity_with_its_unit():
    for group in GROUPS.values():
        for v in group.variables:
            assert QUANTITIES[v.name].unit == v.unit and QUANTITIES[v.name].description


def test_column_names_carry_the_si_unit():
    assert column_name("tension") == "tension_N"
    assert column_name("reel_acceleration") == "reel_acceleration_m_s2"
    assert column_name("omega_x") == "omega_x_rad_s"
    assert column_name("lift_coefficient") == "lift_coefficient"          # dimensionless
    assert column_name("wind_speed_reference") == "wind_speed_reference_m_s"
