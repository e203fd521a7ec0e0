"""Benchmark of quasi-steady seeds for the family search's cold starts (issue 37, part 4): at each
anchor of a default sweep, a cold start from the generated guess shaped by the quasi-steady
optimum there (its elevation, mean tether length, reel-out airspeed, and a stroke that reels out
at its reel-out speed over the guess's first half period), as a lemniscate and as a circle,
beside the search's own cold starts from the generic guesses (``SweepPolicy.starts``), solved
in the same run on the same workers. It prints each start's outcome and family features, the
order of the families at each anchor, and the iterations and solver seconds of the seeded
starts against the generic ones.

Run: python benchmarks/qsm_seeds.py [--preset ap2] [--workers 2]

What the seed takes from the quasi-steady cycle (:mod:`awesopt.qsm.cycle`) is all it has that
the guess can hold: the guess's reel-out and reel-in halves are symmetric, its pattern's size is
the configuration's, and the quasi-steady cycle has no stroke of its own (its power does not
depend on one), hence the stroke from the reel-out speed.
"""

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from awesopt import load_preset
from awesopt.curve.execution import SOLVERS, Request, solve_request
from awesopt.curve.grid import coarse_wind_speeds
from awesopt.curve.sweep import Sweep
from awesopt.ocp.guess import generate
from awesopt.qsm.cycle import optimal_cycle
from awesopt.runtime import limit_blas_threads, process_pool

sys.path.insert(0, str(Path(__file__).parent))
from scouting import describe  # noqa: E402


@dataclasses.dataclass(frozen=True)
class Seeded:
    """A variant of the generated guess, as :class:`awesopt.ocp.guess.StartGuess` is one, that
    also sets the guess's airspeed: the numerics' ``guess_*`` values it sets, as pairs."""

    values: tuple

    def applied_to(self, numerics):
        return dataclasses.replace(numerics, **dict(self.values))


def seed(configuration, wind: float, shape: str):
    """The guess variant from the quasi-steady optimum at ``wind`` [m/s], and that optimum."""
    system, numerics = configuration.system, configuration.numerics
    qsm = optimal_cycle(system, wind)
    if not qsm.feasible:
        return None, qsm
    env = system.envelope
    values = {"guess_shape": shape, "guess_elevation": qsm.elevation,
              "guess_airspeed": qsm.reel_out.airspeed, "guess_stroke": 0.0,
              "guess_tether_length": qsm.tether_length}
    period = generate(system, Seeded(tuple(values.items())).applied_to(numerics), wind,
                      np.array([0.0])).period
    stroke = min(qsm.reel_out.reel_speed * period / 2.0,
                 env.tether_length_max - env.tether_length_min)
    values["guess_stroke"] = float(stroke)
    values["guess_tether_length"] = float(min(max(qsm.tether_length - stroke / 2.0,
                                                  env.tether_length_min),
                                              env.tether_length_max - stroke))
    return Seeded(tuple(values.items())), qsm


def solve_seeded(configuration, wind, variant):
    """A cold start from ``variant`` in a worker (the configuration's solver, as a sweep's)."""
    limit_blas_threads()
    return SOLVERS.get(configuration).cold(wind, variant)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    configuration = load_preset(args.preset)
    starts = Sweep(configuration, coarse_wind_speeds()).starts
    anchors = sorted({w for _, w in starts})
    seeded, qsms = [], {}
    for w in anchors:
        for shape in ("lemniscate", "circle"):
            variant, qsms[w] = seed(configuration, w, shape)
            if variant is not None:
                seeded.append((f"qsm {shape}", w, variant))
    with process_pool(args.workers) as pool:
        t = time.perf_counter()
        generic = [f.result() for f in [pool.submit(solve_request, configuration,
                                                    Request(w, guess=g)) for g, w in starts]]
        generic_wall = time.perf_counter() - t
        t = time.perf_counter()
        from_qsm = [f.result() for f in [pool.submit(solve_seeded, configuration, w, v)
                                         for _, w, v in seeded]]
        seeded_wall = time.perf_counter() - t
    print(f"{args.preset}: the search's {len(starts)} generic cold starts and "
          f"{len(seeded)} quasi-steady seeded ones, {args.workers} workers")
    for w in anchors:
        q = qsms[w]
        print(f"\nat {w:g} m/s, quasi-steady: " + (
            f"{q.average_power:.0f} W, elevation {math.degrees(q.elevation):.1f} deg, "
            f"tether {q.tether_length:.0f} m, reel-out {q.reel_out.reel_speed:.2f} m/s at "
            f"{q.reel_out.airspeed:.1f} m/s airspeed" if q.feasible else q.reason))
        rows = [(g, r) for (g, sw), r in zip(starts, generic) if sw == w]
        rows += [(name, r) for (name, sw, _), r in zip(seeded, from_qsm) if sw == w]
        for name, r in rows:
            print(f"  {name:>15s}  {describe(r)}")
        for (name, sw, v), r in zip(seeded, from_qsm):
            if sw == w:
                values = dict(v.values)
                print(f"  {name:>15s}  seed: tether {values['guess_tether_length']:.0f} m + "
                      f"{values['guess_stroke']:.0f} m stroke")
        best = max((r.average_power for _, r in rows if r.verified), default=math.nan)
        print(f"  best verified {best:.1f} W: " + ", ".join(
            f"{name} {r.average_power / best - 1:+.2%}" for name, r in rows if r.verified))
    it_g, s_g = sum(r.iterations for r in generic), sum(r.solve_time for r in generic)
    it_q, s_q = sum(r.iterations for r in from_qsm), sum(r.solve_time for r in from_qsm)
    print(f"\n| starts | solves | iterations | solver s | wall s |\n|---|---|---|---|---|\n"
          f"| generic (the search's) | {len(generic)} | {it_g} | {s_g:.1f} | {generic_wall:.1f} |\n"
          f"| quasi-steady seeded | {len(from_qsm)} | {it_q} | {s_q:.1f} | {seeded_wall:.1f} |")
    per_g, per_q = it_g / len(generic), it_q / max(1, len(from_qsm))
    print(f"iterations a start: generic {per_g:.0f}, seeded {per_q:.0f} ({per_q / per_g:.2f})")


if __name__ == "__main__":
    limit_blas_threads()
    main()
