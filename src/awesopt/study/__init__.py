"""The study layer: design, scaling and sensitivity studies, many configurations (one at a time,
grids, scaling), each case a power curve and its energy yield, run on Dask and resumable.

- :mod:`~awesopt.study.spec`: the study file, its cases (``load``, ``loads``, ``scaled``);
- :mod:`~awesopt.study.run`: the cases on a cluster (``run``, ``run_case``; the module keeps
  them, so that ``awesopt.study.run`` stays the module);
- :mod:`~awesopt.study.result`: ``StudyResult`` and its table, ``StudyIncomplete``.
"""

from awesopt.study.result import CaseResult, StudyIncomplete, StudyResult
from awesopt.study.run import DASHBOARD_ADDRESS
from awesopt.study.spec import KINDS, MAX_CASES, Case, Study, load, loads, scaled

__all__ = ["DASHBOARD_ADDRESS", "KINDS", "MAX_CASES", "Case", "CaseResult", "Study",
           "StudyIncomplete", "StudyResult", "load", "loads", "scaled"]
