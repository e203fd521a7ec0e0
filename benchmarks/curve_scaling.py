"""How one power curve's wall time scales with the number of workers (issue 22, lever 6: a curve
over a cluster), from a stored curve, without a cluster: the sweep of this checkout is replayed
on a copy of the store under its own key, and every solve it reads back takes, in a pool of N
threads, its stored solver seconds times ``--scale`` asleep. So the replay keeps the sweep's
own schedule (which solves wait for which: the search's cold starts at their anchors, the
passes' chains, the branches, the consistency rounds, the infill) and only the solves' lengths
are the stored ones. A replay with the store's own worker count should come out near the
stored run's wall time; with more workers it says what a cluster could gain, and with
unlimited workers the critical path. The solves a real run makes ahead where a worker would
idle (since 0.11.0: infill midpoints during the continuation's last chain) are not made ahead in
the replay, so on few workers it comes out above the run.

The store is a default ``awesopt assess`` sweep's (``benchmarks/power_curve.py --out DIR``
writes ``DIR/run1``).

Run: python benchmarks/curve_scaling.py STORE [--preset ap2] [--workers 1 2 4 8 64]
                                              [--scale 0.05]
Baseline: the replay on one worker (the sum of the solves on the sweep's schedule).
"""

import argparse
import concurrent.futures as futures
import json
import shutil
import time
from pathlib import Path

from awesopt import load_preset
from awesopt.curve import sweep as sweep_module
from awesopt.curve.execution import Request
from awesopt.curve.ledger import Ledger
from awesopt.curve.stepping import Stepper
from awesopt.energy import wind_resource
from awesopt.energy.aep import relative_interval_errors
from awesopt.runtime import limit_blas_threads
from sweep_work import store_copy
from warm_steps import stored


class Asleep:
    """A stand-in solve: its stored seconds."""

    def __init__(self, seconds: float, value=None):
        self.seconds, self.value = seconds, value


class Replay(futures.Executor):
    """The replay's executor: a solve read back (:class:`Asleep`) or a cold start of the search
    (its stored optimum) sleeps its stored seconds times ``scale`` on one of ``workers``
    threads; any other solve is one the store does not hold."""

    def __init__(self, workers: int, scale: float, cold: dict):
        self.pool, self.scale, self.cold = futures.ThreadPoolExecutor(workers), scale, cold

    def submit(self, fn, /, *args, **kwargs):
        request = args[-1]
        if isinstance(request, Request) and request.guess:
            point, cycle = self.cold[(request.guess, request.wind)]
            request = Asleep(point.seconds, cycle)
        if not isinstance(request, Asleep):
            raise RuntimeError(f"the replay needs a solve the store does not hold "
                               f"({request.wind:g} m/s): replay a store of this checkout's rules")
        return self.pool.submit(self._sleep, request)

    def _sleep(self, asleep: Asleep):
        time.sleep(self.scale * asleep.seconds)
        return asleep if asleep.value is None else asleep.value    # the driver waits on None

    def shutdown(self, wait=True, **kwargs):
        self.pool.shutdown(wait)


def replay(store: Path, preset: str, workers: int, scale: float):
    """The sweep on a copy of ``store`` with each solve read back taking its stored seconds times
    ``scale`` on one of ``workers`` threads: (wall seconds / scale, the curve, solves timed).

    Two public pieces of the sweep are wrapped: a warm solve read back
    (:meth:`~awesopt.curve.stepping.Stepper.warm`) then takes its time on the pool, and the
    search's stored cold starts are not read back (:meth:`~awesopt.curve.ledger.Ledger.load`)
    but submitted, so that each runs on the pool for its seconds and the passes wait for it at
    its anchor, as in a real run."""
    key, copy = store_copy(store, "curve-scaling-")
    config = load_preset(preset)
    classes = [wind_resource.iec_class(c, site=config.system.site) for c in ("I", "II")]
    cold = {(section.removeprefix("search-"), w): record for (section, w), record
            in stored(copy).items() if section.startswith("search-")}
    executor = Replay(workers, scale, cold)
    warm, load = Stepper.warm, Ledger.load
    timed: set = set()

    def timed_warm(self, start, w, phase, intervals=0, subdivided=True, reading=None):
        outcome = yield from warm(self, start, w, phase, intervals, subdivided, reading)
        if outcome.resumed and id(outcome) not in timed:      # read back: it takes its time
            timed.add(id(outcome))
            yield Asleep(outcome.point.seconds)
        return outcome

    def load_warm_only(self, section, wind):
        return None if section.startswith("search-") else load(self, section, wind)

    Stepper.warm, Ledger.load = timed_warm, load_warm_only
    fingerprint = sweep_module.fingerprint
    sweep_module.fingerprint = lambda configuration, plan: key      # the store's own key
    try:
        start = time.perf_counter()
        # no solve made ahead (ahead=False): a replay cannot make one the store does not hold
        curve = sweep_module.sweep(config, store=copy, executor=executor, workers=workers,
                                   ahead=False, interval_errors=relative_interval_errors(classes))
        wall = time.perf_counter() - start
    finally:
        Stepper.warm, Ledger.load = warm, load
        sweep_module.fingerprint = fingerprint
        executor.shutdown()
        shutil.rmtree(copy.parent, ignore_errors=True)
    return wall / scale, curve, len(timed)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("store", type=Path)
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2, 4, 8, 64])
    parser.add_argument("--scale", type=float, default=0.05)
    args = parser.parse_args()
    store = next(args.store.glob("*/inputs.json")).parent
    saved = [json.loads(f.read_text()) for f in store.glob("*/w_*/point.json")]
    solver = sum(r["point"]["seconds"] for r in saved)
    print(f"{store}: {len(saved)} stored solves, {solver:.0f} solver seconds")
    rows, baseline = [], None
    for n in args.workers:
        wall, curve, timed = replay(args.store, args.preset, n, args.scale)
        baseline = baseline or wall
        rows.append((n, wall, timed, curve.meta.phases_s))
        print(f"  {n:3d} workers: {wall:6.0f} s (ratio to one worker {baseline / wall:4.2f}x, "
              f"{solver / (n * wall):4.0%} of the workers busy); {timed} solves read back"
              + "".join(f", {k} {v / args.scale:.0f} s" for k, v in curve.meta.phases_s.items()
                        if v), flush=True)
    print("| workers | curve [s] | ratio to one worker | workers busy |\n|---|---|---|---|")
    for n, wall, _, _ in rows:
        print(f"| {n} | {wall:.0f} | {baseline / wall:.2f}x | {solver / (n * wall):.0%} |")


if __name__ == "__main__":
    limit_blas_threads()
    main()
