"""Outputs, written after the computation.

- :mod:`~awesopt.outputs.write`: ``write_assessment``, ``write_power_curve``, ``write_cycle``,
  ``write_study``, ``run_study``, ``write_quasi_steady``, ``open_results``, ``manifest``;
- :mod:`~awesopt.outputs.folder`: a results folder held by one run (its lock, its owner, the
  files it wrote, no link followed out of it);
- :mod:`~awesopt.outputs.awesio`: the power curve and the operational constraints in awesIO;
- :mod:`~awesopt.outputs.plots`: figures (outside pyplot);
- :mod:`~awesopt.outputs.report`: the HTML report (interactive 3-D paths, offline);
- :mod:`~awesopt.outputs.progress`: ``progress_display`` (a live bar, or lines in a log).
"""
