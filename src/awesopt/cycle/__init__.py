"""One cycle at one wind speed.

- :mod:`~awesopt.cycle.solver`: ``CycleSolver`` (``cold``, ``warm``), ``solve_cycle``,
  ``best_start``, ``descent``, the ``Solver`` protocol;
- :mod:`~awesopt.cycle.seeds`: ``Seeds``, ``shipped_seeds``, ``folder_seeds``, ``write_seeds``
  (a curve's verified optima to start a cycle from);
- :mod:`~awesopt.cycle.result`: ``CycleResult``, ``StepReport``, ``flight_angles``,
  ``cycle_digest``, ``resample``;
- :mod:`~awesopt.cycle.summary`: ``CycleSummary``, ``Grid`` (light: no CasADi);
- :mod:`~awesopt.cycle.verification`: ``Verifier``, ``Checks``;
- :mod:`~awesopt.cycle.families`: ``Features``, ``features``;
- :mod:`~awesopt.cycle.serialization`: ``save_cycle``, ``load_cycle``, ``summary_table``.
"""
