"""The quasi-steady layer: a pumping cycle of the same system in seconds, for estimates, seeds
and sanity checks of the optimal-control results.

- :mod:`~awesopt.qsm.phases`: one phase in steady flight (``phase``, ``Phase``, the wing's
  ``wing_coefficients``);
- :mod:`~awesopt.qsm.cycle`: the power-optimal cycle at one wind speed (``optimal_cycle``,
  ``QuasiSteadyCycle``, ``cycle_power``).
"""
