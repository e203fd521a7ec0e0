"""Behaviour unchanged, measured: the cycle at one wind speed to the bit, and a power curve point
for point against a recorded one.

Run: python benchmarks/behaviour.py cycle [--wind 10] [--search] [--out FILE]
         (every guess of the family search at that speed: its status, power, iterations and a
         digest of the whole trajectory; with --out, kept as JSON)
     python benchmarks/behaviour.py compare BEFORE.json AFTER.json
     python benchmarks/behaviour.py curve CURVE.csv [--reference benchmarks/records/power_curve_ap2.csv]
         (status, power and provenance of every wind speed, and the largest difference)

A refactoring that claims "behaviour unchanged" runs ``cycle`` before and after and ``compare``s
them, and runs the curve benchmark after and ``curve`` against the record.
"""

import argparse
import csv
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

RECORD = Path(__file__).parent / "records" / "power_curve_ap2.csv"


def trajectory_digest(result) -> str:
    """sha256 of every trajectory array (states, controls, algebraic variables, in name order)
    and the time grid: equal only for bit-identical solves."""
    digest = hashlib.sha256()
    for group in (result.states, result.controls, result.algebraic):
        for name in sorted(group):
            digest.update(name.encode() + np.ascontiguousarray(group[name], dtype=float).tobytes())
    digest.update(np.ascontiguousarray(result.time, dtype=float).tobytes())
    return digest.hexdigest()


def cycle(args):
    import awesopt
    solve_cycle = getattr(awesopt, "solve_cycle", None)
    if solve_cycle is None:                                   # before the public API re-export
        from awesopt.cycle.solver import solve_cycle
    config = awesopt.load_preset(args.preset)
    t = time.perf_counter()
    best = solve_cycle(config, args.wind, search=args.search)
    seconds = time.perf_counter() - t
    rows = {}
    for result in [best, *best.others.values()]:
        rows[result.guess] = {"status": result.status, "power_W": result.average_power,
                              "iterations": result.iterations, "digest": trajectory_digest(result)}
        print(f"{result.guess:>11s}  {result.status:10s}  P = {result.average_power / 1e3:8.4f} kW"
              f"  {result.iterations:5d} it  {rows[result.guess]['digest'][:20]}")
    print(f"best: {best.guess}, {seconds:.0f} s")
    if args.out:
        Path(args.out).write_text(json.dumps({"best": best.guess, "seconds": seconds,
                                              "guesses": rows}, indent=1))


def compare(args):
    before, after = (json.loads(Path(p).read_text()) for p in (args.before, args.after))
    same = before["best"] == after["best"] and before["guesses"] == after["guesses"]
    for name in before["guesses"]:
        b, a = before["guesses"][name], after["guesses"].get(name)
        print(f"{name:>11s}  {'identical' if a == b else 'DIFFERENT'}  {b['digest'][:16]}  "
              f"{(a or {}).get('digest', '-')[:16]}")
    print("the same cycle, to the bit" if same else "DIFFERENT")
    return 0 if same else 1


def _read(path):
    with open(path, newline="") as f:
        return {float(r["wind_speed_reference_m_s"]): r for r in csv.DictReader(f)}


def curve(args):
    before, after = _read(args.reference), _read(args.curve)
    different = 0
    largest = 0.0
    for w in sorted(set(before) | set(after)):
        b, a = before.get(w), after.get(w)
        keys = ("status", "average_power_electrical_W", "source")
        same = b is not None and a is not None and all(b[k] == a[k] for k in keys)
        if b and a and b["status"] == a["status"] == "verified":
            pb, pa = float(b["average_power_electrical_W"]), float(a["average_power_electrical_W"])
            largest = max(largest, abs(pa - pb) / abs(pb))
        different += not same
        if not same:
            print(f"w = {w:5.2f}: {b and b['status']} {b and b['average_power_electrical_W']} "
                  f"{b and b['source']!r} -> {a and a['status']} "
                  f"{a and a['average_power_electrical_W']} {a and a['source']!r}")
    print(f"{len(after)} speeds, {different} different in status, power or provenance; "
          f"largest relative power difference {largest:.2e}")
    return 0 if different == 0 else 1


def main():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="what", required=True)
    c = sub.add_parser("cycle")
    c.add_argument("--wind", type=float, default=10.0)
    c.add_argument("--preset", default="ap2")
    c.add_argument("--out")
    c.add_argument("--search", action="store_true",
                   help="the family search beside the seeds (every cold start: minutes)")
    m = sub.add_parser("compare")
    m.add_argument("before")
    m.add_argument("after")
    k = sub.add_parser("curve")
    k.add_argument("curve")
    k.add_argument("--reference", default=str(RECORD))
    args = parser.parse_args()
    return {"cycle": cycle, "compare": compare, "curve": curve}[args.what](args) or 0


if __name__ == "__main__":
    sys.exit(main())
