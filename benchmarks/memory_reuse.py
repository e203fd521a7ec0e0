"""Benchmark: the system time of IPOPT's factorisations with and without
:func:`awesopt.runtime.reuse_freed_memory` (glibc's M_TOP_PAD, which every solver sets when built;
"default" here keeps it from doing so), on one warm step from the shipped seed at 10 m/s, each solve
in a fresh process, alternating, so that the machine's drift falls on both alike. Prints, per run,
the solve's wall, user and system seconds (the process's own, around the solve only), its iterations
and power, and the medians.

Run: python benchmarks/memory_reuse.py [--runs 3] [--target 11]
"""

import argparse
import json
import statistics
import subprocess
import sys

CHILD = """
import json, resource, sys, time
import awesopt.cycle.solver
from awesopt import load_preset
from awesopt.cycle.seeds import shipped_seeds
from awesopt.cycle.solver import CycleSolver
from awesopt.runtime import limit_blas_threads, reuse_freed_memory
limit_blas_threads()
if sys.argv[1] == "padded":
    padded = reuse_freed_memory()
else:
    padded = False
    awesopt.cycle.solver.reuse_freed_memory = lambda: False
config = load_preset("ap2")
solver = CycleSolver(config)
start = shipped_seeds(config).starts(10.0, solver.numerics)[0]
solver.warm(10.0, start, fallback=False)          # builds the warm step's instance
before, t = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
result = solver.warm(float(sys.argv[2]), start, fallback=False)
wall, after = time.perf_counter() - t, resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"padded": padded, "wall": wall, "user": after.ru_utime - before.ru_utime,
                  "sys": after.ru_stime - before.ru_stime, "iterations": result.iterations,
                  "power": result.average_power, "rss_mb": after.ru_maxrss / 1024}))
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--target", type=float, default=11.0)
    args = parser.parse_args()
    rows = {"default": [], "padded": []}
    for run in range(args.runs):
        for mode in rows:
            out = subprocess.run([sys.executable, "-c", CHILD, mode, str(args.target)],
                                 capture_output=True, text=True, check=True).stdout
            row = json.loads(out.strip().splitlines()[-1])
            rows[mode].append(row)
            print(f"run {run + 1} {mode:<8} (set: {row['padded']!s:<5}) wall {row['wall']:6.2f} s "
                  f"user {row['user']:6.2f} s sys {row['sys']:5.2f} s  {row['iterations']} it "
                  f"{row['power']:.6f} W  peak {row['rss_mb']:.0f} MB", flush=True)
    medians = {mode: {k: statistics.median(r[k] for r in rs) for k in ("wall", "user", "sys")}
               for mode, rs in rows.items()}
    for mode, m in medians.items():
        print(f"median {mode:<8} wall {m['wall']:6.2f} s user {m['user']:6.2f} s "
              f"sys {m['sys']:5.2f} s")
    print(f"ratio of the medians' wall, default / padded: "
          f"{medians['default']['wall'] / medians['padded']['wall']:.2f}x")


if __name__ == "__main__":
    main()
