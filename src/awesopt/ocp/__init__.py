"""The optimal-control layer.

- :mod:`~awesopt.ocp.collocation`: ``RadauCollocation``;
- :mod:`~awesopt.ocp.transcription`: ``PeriodicOCP`` (eqs. 23-24, one step per equation),
  ``Parameters``;
- :mod:`~awesopt.ocp.solver`: ``IpoptSolver``, ``Solution``, the iteration limit and options;
- :mod:`~awesopt.ocp.guess`: the generated initial guesses, ``GUESSES``;
- :mod:`~awesopt.ocp.homotopy`: the homotopy's steps and the wind-speed continuation.
"""
