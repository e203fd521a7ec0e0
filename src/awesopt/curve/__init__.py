"""The power curve.

- :mod:`~awesopt.curve.policy`: ``SweepPolicy``, ``anchor_speeds``, ``placed_starts``;
- :mod:`~awesopt.curve.sweep`: ``Sweep``, ``sweep``;
- :mod:`~awesopt.curve.candidates`: ``Outcome``, ``best_of``, ``runners_up``;
- :mod:`~awesopt.curve.execution`: ``Request``, ``solve_request``, ``SOLVERS``, the executors
  (``InlineExecutor``, ``StoredOnly``; the pool of processes is ``awesopt.runtime.process_pool``);
- :mod:`~awesopt.curve.store`: ``PointStore``, ``fingerprint``;
- :mod:`~awesopt.curve.power_curve`: ``PowerCurve``, ``PowerCurvePoint``, ``Provenance``,
  ``read_power_curve``, ``wind_speed_grid`` (light: no CasADi).
"""
