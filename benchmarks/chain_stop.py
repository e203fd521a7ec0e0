"""The most a chain-stop rule could save on a stored power curve (issue 37, part 2), from the
store's records alone, before the rule is built.

The rule: a continuation chain whose power stays below the best known at its speed by more than
a margin at two successive speeds stops there (the consistency pass still tries the winner's
neighbours from it). Here the best known at a speed is the best verified power any stored solve
reached there, in any phase: more than a pass can know when it decides (the other pass's point
at best, and the later phases' improvements not at all), so the rule stops chains at least as
early here as it could in a sweep, and the solves counted are an upper bound of its saving.
A stopped chain's later steps are counted as saved; one that was the best at its speed is a
point the rule would have lost.

A chain is followed through the store: a continuation solve's start is the stored solve whose
cycle it was warm-started from (its section, ``warm-from-<digest>``), and a chain starts at a
cold start of the search (or at a solve whose start is not a continuation step).

Run: python benchmarks/chain_stop.py STORE [--margins 0.005 0.01 0.02 0.03]
STORE: a sweep's store (``awesopt assess --out DIR`` writes ``DIR/points``). Prints, for each
margin, the continuation's solves and iterations the rule would not make, as a ratio to the
whole store's (the baseline: every solve of the stored run), and the best points it would lose.
"""

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from awesopt.cycle.result import cycle_digest
from awesopt.cycle.serialization import cycle_from_texts


@dataclass(frozen=True)
class Solve:
    """One stored solve: its speed [m/s], phase, family, verified power [W] (nan otherwise),
    iterations, solver seconds, and the digests (:func:`~awesopt.cycle.result.cycle_digest`) of
    its cycle and of the cycle it was warm-started from ("" for none)."""

    wind: float
    phase: str
    family: str
    power: float
    iterations: int
    seconds: float
    cycle: str
    start: str


def cycle_key(folder: Path, files: dict) -> str:
    """The digest a warm start from this stored cycle is filed under
    (:func:`~awesopt.cycle.result.cycle_digest`), read from the files without changing them
    ("": a point without a cycle)."""
    if not files:
        return ""
    names = sorted(files, key=lambda n: not n.endswith(".json"))
    return cycle_digest(cycle_from_texts(*((folder / n).read_text() for n in names)))


def stored_solves(store: Path) -> list[Solve]:
    """Every solve the store holds (its sections' ``w_*/point.json``)."""
    solves = []
    for f in sorted(store.glob("*/*/w_*/point.json")):
        record = json.loads(f.read_text())
        point = record["point"]
        cycle = cycle_key(f.parent, record["files"])
        section = f.parent.parent.name
        warm = section.startswith("warm-from-")
        start = section[len("warm-from-"):].split("-")[0] if warm else ""
        power = (point["summary"]["average_power_electrical"] if point["status"] == "verified"
                 else math.nan)
        solves.append(Solve(point["wind_speed_reference"], point["provenance"]["phase"],
                            point["provenance"]["family"], power, point["iterations"],
                            point["seconds"], cycle, start))
    return solves


def best_known(solves: list[Solve]) -> dict[float, float]:
    """The best verified power at each speed over every stored solve [W]."""
    best: dict[float, float] = {}
    for s in solves:
        if not math.isnan(s.power):
            best[s.wind] = max(best.get(s.wind, -math.inf), s.power)
    return best


def stopped(solves: list[Solve], margin: float) -> list[Solve]:
    """The continuation solves the rule with ``margin`` would not make (see the module)."""
    best = best_known(solves)
    by_cycle = {s.cycle: s for s in solves if s.cycle}

    def below(s: Solve | None) -> bool:
        return (s is not None and s.wind in best and not math.isnan(s.power)
                and s.power < best[s.wind] - margin * abs(best[s.wind]))

    def start_of(s: Solve) -> Solve | None:
        return by_cycle.get(s.start) if s.start else None

    decided: dict[int, bool] = {}

    def is_stopped(s: Solve) -> bool:
        if id(s) in decided:
            return decided[id(s)]
        decided[id(s)] = False                         # no cycle of starts: a chain is a path
        parent = start_of(s)
        grandparent = start_of(parent) if parent is not None else None
        result = s.phase == "continuation" and parent is not None and (
            (parent.phase == "continuation" and is_stopped(parent))
            or (below(parent) and below(grandparent)))
        decided[id(s)] = result
        return result

    return [s for s in solves if is_stopped(s)]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("store", type=Path)
    parser.add_argument("--margins", type=float, nargs="+", default=[0.005, 0.01, 0.02, 0.03])
    args = parser.parse_args()
    solves = stored_solves(args.store)
    if not solves:
        sys.exit(f"{args.store}: no stored points")
    best = best_known(solves)
    total_it = sum(s.iterations for s in solves)
    total_s = sum(s.seconds for s in solves)
    continuation = [s for s in solves if s.phase == "continuation"]
    print(f"{args.store}: {len(solves)} solves, {total_it} iterations, {total_s:.1f} solver s; "
          f"continuation {len(continuation)} solves, "
          f"{sum(s.iterations for s in continuation)} iterations")
    print("| margin | solves stopped | iterations | solver s | of the store's iterations "
          "| best points lost |\n|---|---|---|---|---|---|")
    for margin in args.margins:
        skip = stopped(solves, margin)
        lost = [s for s in skip if not math.isnan(s.power) and s.power >= best[s.wind]]
        print(f"| {margin:.3f} | {len(skip)} | {sum(s.iterations for s in skip)} | "
              f"{sum(s.seconds for s in skip):.1f} | "
              f"{sum(s.iterations for s in skip) / total_it:.3f} | "
              f"{', '.join(f'{s.wind:g} m/s' for s in lost) or 'none'} |")
        for s in sorted(skip, key=lambda s: s.wind):
            gap = (s.power / best[s.wind] - 1) if s.wind in best and not math.isnan(s.power) \
                else math.nan
            print(f"    {s.wind:5.2f} m/s  {s.family:22s} {gap:+8.2%}  {s.iterations} it")


if __name__ == "__main__":
    main()
