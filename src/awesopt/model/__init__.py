"""The physics layer (PC2017 sections II and III), every function of floats, arrays and CasADi
symbols alike, SI units inside.

- :mod:`~awesopt.model.variables`: the model's vectors declared once (``STATES``, ``CONTROLS``,
  ``OUTPUTS``, ...: unit, scale, bounds), ``dimensions``;
- :mod:`~awesopt.model.units`: the quantity registry (``QUANTITIES``, ``column_name``), ``KWH``,
  ``MWH``;
- :mod:`~awesopt.model.atmosphere`: density, ``wind_speed`` (eq. 1, power law);
- :mod:`~awesopt.model.aerodynamics`: angles, coefficients, forces and moments (eqs. 7-13),
  ``loyd_power_limit``;
- :mod:`~awesopt.model.tether`: ``tether_drag_coefficient`` (eq. 19);
- :mod:`~awesopt.model.ground_station`: ``mechanical_power``, ``electrical_power`` (eqs. 20-22);
- :mod:`~awesopt.model.dynamics`: ``TetheredAircraft``, the index-1 DAE (eqs. 5-6);
- :mod:`~awesopt.model.feasibility`: ``highest_feasible_wind_speed``, ``infeasibility``,
  ``NoCycleExists``.
"""
