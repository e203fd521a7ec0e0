"""Importing awesopt has no side effects on the process (issue: no hidden global state)."""

import json
import os
import subprocess
import sys

MODULES = ["awesopt", "awesopt.ocp", "awesopt.cycle", "awesopt.sweep", "awesopt.plots",
           "awesopt.report", "awesopt.assessment", "awesopt.cli"]

PROBE = """
import json, os, sys
before = dict(os.environ)
import matplotlib
backend = matplotlib.get_backend()
for name in sys.argv[1:]:
    __import__(name)
after = dict(os.environ)
print(json.dumps({"changed": sorted(k for k in set(before) | set(after)
                                    if before.get(k) != after.get(k)),
                  "backend_before": backend, "backend_after": matplotlib.get_backend()}))
"""


def test_importing_awesopt_changes_no_environment_variable_and_no_matplotlib_backend():
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "MPLBACKEND")}
    out = subprocess.run([sys.executable, "-c", PROBE, *MODULES], env=env, capture_output=True,
                         text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["changed"] == []
    assert result["backend_after"] == result["backend_before"]


def test_building_a_problem_limits_the_blas_threads_unless_the_user_chose():
    probe = ("import os; from awesopt.ocp import limit_blas_threads; limit_blas_threads(); "
             "print(os.environ['OMP_NUM_THREADS'])")
    env = {k: v for k, v in os.environ.items() if k != "OMP_NUM_THREADS"}
    assert subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True,
                          check=True).stdout.strip() == "1"
    env["OMP_NUM_THREADS"] = "2"
    assert subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True,
                          check=True).stdout.strip() == "2"
