"""Study benchmark: the same 4-case study on a local Dask cluster of 1 and of 2 worker processes
(empty stores), its run times and the speed-up; the two tables must be identical.

The speed-up is taken apart from each case's own run time (in its worker): the busy-core
slowdown (the cases' summed time on 2 workers over that on 1: two solves at once on 2 cores),
the imbalance (the speed-up the 1-worker case times allow when dealt to 2 workers in submission
order, as Dask does, against 2) and the rest (cluster start, client, outputs: wall time minus the
cases' time).

Run: python benchmarks/study.py [--intervals 30] [--speeds 10 10.5]
The cases: the AP2 and its altitude floor at 130, 160 and 200 m (one at a time), class 1A.
"""

import argparse
import io
import sys
import tempfile
import time
from pathlib import Path

from awesopt import study as study_module
from awesopt.outputs.write import run_study
from awesopt.runtime import limit_blas_threads

STUDY = """name = "benchmark"
base = "ap2"
wind_resources = ["1A"]
wind_speeds = {speeds}
[numerics]
intervals = {intervals}
[one_at_a_time]
"envelope.altitude_min" = [130.0, 160.0, 200.0]
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--intervals", type=int, default=30)
    parser.add_argument("--speeds", type=float, nargs="+", default=[10.0, 10.5])
    args = parser.parse_args()
    spec = study_module.loads(STUDY.format(speeds=list(args.speeds), intervals=args.intervals))
    assert len(spec.cases) == 4
    seconds, cases, tables = {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            t = time.perf_counter()
            result = run_study(spec, Path(tmp) / f"w{workers}", workers=workers,
                                      stream=io.StringIO())
            seconds[workers] = time.perf_counter() - t
            cases[workers] = list(result.table["run_time_s"])
            tables[workers] = result.table.drop(columns=["run_time_s"])
            print(f"{workers} worker(s): {seconds[workers]:.1f} s; cases "
                  + ", ".join(f"{c:.1f}" for c in cases[workers])
                  + f" s (sum {sum(cases[workers]):.1f} s)", flush=True)
    same = tables[1].equals(tables[2])
    speedup = seconds[1] / seconds[2]
    slowdown = sum(cases[2]) / sum(cases[1])
    balance = sum(cases[1]) / dealt(cases[1], 2)
    print(f"speed-up 2 workers / 1: {speedup:.2f}x; tables identical: {same}")
    print(f"  busy-core slowdown (case time on 2 / on 1): {slowdown:.3f}")
    print(f"  imbalance: the 1-worker case times dealt to 2 workers allow {balance:.2f}x")
    print(f"  rest (wall minus the cases' time): 1 worker {seconds[1] - sum(cases[1]):.1f} s, "
          f"2 workers {seconds[2] - dealt(cases[2], 2):.1f} s")
    print(tables[2].to_string(index=False))
    return 0 if same else 1


def dealt(times: list[float], workers: int) -> float:
    """Makespan of tasks of these durations given in order to the first free of ``workers``."""
    free = [0.0] * workers
    for t in times:
        free[free.index(min(free))] += t
    return max(free)


if __name__ == "__main__":
    limit_blas_threads()
    sys.exit(main())
