"""Outputs, written after the computation.

- :mod:`~awesopt.outputs.write`: ``write_assessment``, ``write_study``, ``run_study``,
  ``write_quasi_steady``, ``manifest``;
- :mod:`~awesopt.outputs.awesio`: the power curve and the operational constraints in awesIO;
- :mod:`~awesopt.outputs.plots`: figures (outside pyplot);
- :mod:`~awesopt.outputs.report`: the HTML report (interactive 3-D paths, offline);
- :mod:`~awesopt.outputs.progress`: ``progress_display`` (a live bar, or lines in a log).
"""
