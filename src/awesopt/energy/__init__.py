"""Energy.

- :mod:`~awesopt.energy.wind_resource`: ``weibull``, ``iec_class``, measured distributions,
  awesIO wind resources;
- :mod:`~awesopt.energy.aep`: ``energy_yield``, ``EnergyYield``;
- :mod:`~awesopt.energy.assessment`: ``assess``, ``Assessment`` (computes; writes nothing);
- :mod:`~awesopt.energy.quasi_steady`: ``assess_quasi_steady``, its curve and yield.
"""
