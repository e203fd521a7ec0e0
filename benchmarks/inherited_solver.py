"""Benchmark: the cost of an IPOPT iteration in a forked worker that inherits its parent's built
solver (as a sweep's pool does, :func:`awesopt.runtime.process_pool`) against one that builds its
own after the fork. Two workers at once, as in a sweep; each makes one warm solve first (not
counted: it builds the warm step's instance), then the same warm steps from the shipped seed at
10 m/s in both modes. The modes alternate, so that the machine's drift falls on both alike.

Prints, per worker and mode: the steps' IPOPT iterations and solver seconds, the seconds an
iteration, the worker's minor page faults an iteration, and the ratio of the modes' medians.

Run: python benchmarks/inherited_solver.py [--runs 2] [--targets 10.5 11 9.5] [--chain]
                                          [--limit 250] [--modes own inherited]
"""

import argparse
import contextlib
import multiprocessing
import resource
import statistics
import time

from awesopt import load_preset
from awesopt.cycle.seeds import shipped_seeds
from awesopt.cycle.solvers import SOLVERS
from awesopt.runtime import limit_blas_threads


def work(config, targets, chain, limit, queue):
    """In a worker: a warm-up solve, then a warm step to each target (from the seed, or with
    ``chain`` from the step before, as a sweep's chain does); its figures on ``queue``."""
    solver = SOLVERS.get(config)                     # inherited, or built here
    start = shipped_seeds(config).starts(10.0, solver.numerics)[0]
    solver.warm(10.0, start, fallback=False)
    before, t = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
    iterations, seconds, powers = 0, 0.0, []
    for w in targets:
        result = solver.warm(w, start, fallback=False, max_iterations=limit)
        if chain and result.status in ("verified", "unverified"):
            start = result
        iterations += result.iterations
        seconds += result.solve_time
        powers.append(round(result.average_power, 6))
    after = resource.getrusage(resource.RUSAGE_SELF)
    queue.put({"iterations": iterations, "seconds": seconds, "wall": time.perf_counter() - t,
               "faults": after.ru_minflt - before.ru_minflt, "powers": powers})


def run(mode: str, targets: list[float], chain: bool = False, limit=None) -> list[dict]:
    """Both workers' figures in ``mode`` ("inherited" or "own")."""
    config = load_preset("ap2")
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    with contextlib.ExitStack() as stack:
        if mode == "inherited":                      # built here, for the block only
            stack.enter_context(SOLVERS.lent(config))
        workers = [context.Process(target=work, args=(config, targets, chain, limit, queue))
                   for _ in range(2)]
        for p in workers:
            p.start()
    rows = [queue.get() for _ in workers]
    for p in workers:
        p.join()
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--targets", type=float, nargs="+", default=[10.5, 11.0, 9.5])
    parser.add_argument("--chain", action="store_true",
                        help="each step from the one before (a sweep's chain), not the seed")
    parser.add_argument("--limit", type=int, default=None,
                        help="each step's iteration limit, as a sweep's warm steps have")
    parser.add_argument("--modes", nargs="+", default=["own", "inherited"],
                        choices=["own", "inherited"])
    args = parser.parse_args()
    per_iteration = {"own": [], "inherited": []}
    for number in range(args.runs):
        for mode in args.modes:
            for row in run(mode, args.targets, args.chain, args.limit):
                s_it = row["seconds"] / row["iterations"]
                per_iteration[mode].append(s_it)
                print(f"run {number + 1} {mode:<9} {row['iterations']:4d} it "
                      f"{row['seconds']:6.1f} solver s ({row['wall']:6.1f} s wall) "
                      f"{s_it:.3f} s/it {row['faults'] / row['iterations']:7.0f} faults/it "
                      f"{row['powers']}", flush=True)
    if len(args.modes) < 2:
        return
    own, inherited = (statistics.median(per_iteration[m]) for m in ("own", "inherited"))
    print(f"median seconds an iteration: own {own:.3f}, inherited {inherited:.3f}; "
          f"ratio inherited / own (the baseline): {inherited / own:.2f}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
