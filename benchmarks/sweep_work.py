"""What each solve of a stored power curve did for the curve, and what a change of the sweep's
rules would save (issue 22, lever 4: less work per curve).

The store is a default ``awesopt assess`` sweep's (``benchmarks/power_curve.py --out DIR`` writes
``DIR/run1``; ``awesopt assess --out DIR`` writes ``DIR/points``). First, from its records alone:
solves, iterations and solver seconds per phase, and how many of them are the curve's points.
Then the sweep is replayed on a copy of the store under the store's own key (so that the rules
of this checkout, or a variant, read the solves it holds): the solves the replay reads are
counted at their stored cost, the ones it needs beyond them are solved for real and counted at
theirs, and the curve is compared with the stored one point by point. A replay with the rules
the store was solved with reads every solve back and solves nothing.

Run: python benchmarks/sweep_work.py STORE [--preset ap2] [--workers 2] [--set FIELD=VALUE ...]
                                         [--wind-speeds W ...]
--wind-speeds replays from another first grid (the infill still adds what it asks for).
--set replays with a field of the sweep's policy changed (``awesopt.curve.policy.SweepPolicy``,
e.g. ``--set max_branches=1``; a tuple as a Python literal). It prints the replay's solver
seconds as a ratio to the store's (the baseline: the rules the store was solved with).
"""

import argparse
import ast
import collections
import dataclasses
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

from awesopt import load_preset
from awesopt.curve import sweep as sweep_module
from awesopt.curve.ledger import Ledger
from awesopt.curve.policy import SweepPolicy
from awesopt.energy import wind_resource
from awesopt.energy.aep import relative_interval_errors
from awesopt.runtime import limit_blas_threads


def records(store: Path):
    """The store's records: (section, wind, point dict, saved time)."""
    rows = []
    for f in sorted(store.glob("*/*/w_*/point.json")):
        record = json.loads(f.read_text())
        rows.append((f.parent.parent.name, record["point"]["wind_speed_reference"],
                     record["point"], record["saved"]))
    return rows


def work_table(rows, title):
    table = collections.defaultdict(lambda: [0, 0, 0.0])
    for _, _, point, _ in rows:
        entry = table[point["provenance"]["phase"]]
        entry[0] += 1
        entry[1] += point["iterations"]
        entry[2] += point["seconds"]
    print(title)
    print("| phase | solves | iterations | solver seconds |\n|---|---|---|---|")
    for phase, (n, iterations, seconds) in table.items():
        print(f"| {phase} | {n} | {iterations} | {seconds:.1f} |")
    n, iterations, seconds = (sum(v[k] for v in table.values()) for k in range(3))
    print(f"| all | {n} | {iterations} | {seconds:.1f} |")


def store_copy(store: Path, prefix: str) -> tuple[str, Path]:
    """A stored sweep's key and an unlocked copy of it in a new temporary folder (a replay
    writes there, never into ``store``; remove ``copy.parent`` after)."""
    key = json.loads(next(store.glob("*/inputs.json")).read_text())["fingerprint"]
    copy = Path(tempfile.mkdtemp(prefix=prefix)) / "store"
    shutil.copytree(store, copy)
    for lock in copy.glob("*/lock"):
        lock.unlink()
    return key, copy


def policy_with(settings: list[str]) -> SweepPolicy:
    """The default policy with ``FIELD=VALUE`` settings (a value as a Python literal)."""
    fields = {f.name for f in dataclasses.fields(SweepPolicy)}
    changes = {}
    for setting in settings:
        name, _, value = setting.partition("=")
        if name not in fields:
            sys.exit(f"--set {setting}: {name!r} is not a field of SweepPolicy")
        try:
            changes[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            sys.exit(f"--set {setting}: {value!r} is not a Python literal")
    return dataclasses.replace(SweepPolicy(), **changes)


def replay(store: Path, preset: str, workers: int, policy: SweepPolicy = SweepPolicy(),
           wind_speeds=None):
    """The sweep of this checkout, with ``policy``, on a copy of ``store`` under its key: (curve,
    solves read, solves made) with each solve's (section, wind, iterations, seconds)."""
    key, copy = store_copy(store, "sweep-work-")
    config = load_preset(preset)
    classes = [wind_resource.iec_class(c, site=config.system.site) for c in ("I", "II")]
    read, made = [], []
    load, save = Ledger.load, Ledger.save

    def counted_load(self, section, wind):
        outcome = load(self, section, wind)
        if outcome is not None:
            read.append((section, wind, outcome.point.iterations, outcome.point.seconds))
        return outcome

    def counted_save(self, section, outcome):
        made.append((section, outcome.point.wind_speed_reference, outcome.point.iterations,
                     outcome.point.seconds))
        save(self, section, outcome)

    fingerprint = sweep_module.fingerprint
    sweep_module.fingerprint = lambda configuration, plan: key
    Ledger.load, Ledger.save = counted_load, counted_save
    try:
        # no solve made ahead (ahead=False): the work is the rules'
        curve = sweep_module.sweep(config, wind_speeds, store=copy, workers=workers,
                                   policy=policy, ahead=False,
                                   interval_errors=relative_interval_errors(classes))
    finally:
        Ledger.load, Ledger.save = load, save
        sweep_module.fingerprint = fingerprint
    shutil.rmtree(copy.parent)
    return curve, read, made


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("store", type=Path)
    parser.add_argument("--preset", default="ap2", help="the preset the store was solved for")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE",
                        help="replay with these fields of the sweep's policy changed")
    parser.add_argument("--wind-speeds", type=float, nargs="+", default=None,
                        help="the first grid [m/s] (default: the sweep's)")
    args = parser.parse_args()
    policy = policy_with(args.set)
    rows = records(args.store)
    if not rows:
        sys.exit(f"{args.store}: no stored points")
    work_table(rows, f"{args.store}: every stored solve")
    t = time.perf_counter()
    curve, read, made = replay(args.store, args.preset, args.workers, policy,
                                 args.wind_speeds)
    elapsed = time.perf_counter() - t
    stored = {(s, w): p for s, w, p, _ in rows}
    used = {(s, w) for s, w, _, _ in read}
    unused = [p for k, p in stored.items() if k not in used]
    changed = f", {', '.join(args.set)}" if args.set else ""
    changed += " from the grid given" if args.wind_speeds else ""
    print(f"\nreplay with this checkout's rules{changed} ({elapsed:.0f} s): {len(read)} solves "
          f"read ({sum(r[2] for r in read)} iterations, {sum(r[3] for r in read):.1f} solver s), "
          f"{len(made)} solved anew ({sum(m[2] for m in made)} iterations, "
          f"{sum(m[3] for m in made):.1f} s), {len(unused)} stored solves not needed "
          f"({sum(p['iterations'] for p in unused)} iterations, "
          f"{sum(p['seconds'] for p in unused):.1f} s)")
    replayed = sum(r[3] for r in read) + sum(m[3] for m in made)
    print(f"solver seconds, replay against the store: {replayed:.1f} / "
          f"{sum(p['seconds'] for p in stored.values()):.1f} = "
          f"{replayed / sum(p['seconds'] for p in stored.values()):.2f}")
    for section, wind, iterations, seconds in made:
        print(f"  solved anew: {wind:g} m/s ({section}), {iterations} iterations, {seconds:.1f} s")
    for p in sorted(unused, key=lambda p: p["wind_speed_reference"]):
        prov = p["provenance"]
        print(f"  not needed: {p['wind_speed_reference']:g} m/s, {prov['phase']} from "
              f"{prov['origin']} [{prov['family']}], {p['status']}, {p['iterations']} it, "
              f"{p['seconds']:.1f} s")
    print("\nthe replayed curve: wind, status, power [W], provenance")
    for point in curve.points:
        print(f"  {point.wind_speed_reference:5.2f} {point.status:10s} {point.power:10.1f}  "
              f"{point.provenance.phase} from {point.provenance.origin}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
