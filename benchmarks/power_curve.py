"""Benchmark of the default AP2 power curve (49 wind speeds, 1 to 25 m/s), end to end and per point.

Run: python benchmarks/power_curve.py [--out DIR] [--workers 1|2]
Goal: the whole curve in at most 3 minutes on the 2-core machines. The anchor (AWEbox) needs about
30 s per wind speed warm-started (5 speeds in 161 s) and computes no AEP.
"""

import argparse
import sys
import tempfile
import time

from awesopt import load_preset
from awesopt.power_curve import sweep, text_progress

ANCHOR_PER_POINT_S = 161.0 / 5


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=None, help="store (default: a fresh temporary folder)")
    parser.add_argument("--preset", default="ap2")
    parser.add_argument("--workers", type=int, choices=(1, 2), default=2)
    args = parser.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="awesopt-bench-")
    t = time.perf_counter()
    curve = sweep(load_preset(args.preset), store=out, progress=text_progress(sys.stdout),
                  workers=args.workers)
    total = time.perf_counter() - t
    counts = curve.status_counts
    per_point = [p.seconds for p in curve.points]
    print(f"total {total:.1f} s with {args.workers} worker(s) for {len(curve.points)} points ({counts}); "
          f"per point: mean {total / len(curve.points):.1f} s, max {max(per_point):.1f} s")
    attempted = [p for p in curve.points if p.source not in ("skipped", "envelope bound")]
    print(f"ratio to the anchor's {ANCHOR_PER_POINT_S:.0f} s per point (over the {len(attempted)} "
          f"points attempted): {ANCHOR_PER_POINT_S / (total / len(attempted)):.1f}x faster")
    print(f"cut-in {curve.cut_in:.2f} m/s, rated {curve.rated_power / 1e3:.2f} kW at "
          f"{curve.rated_wind_speed:.1f} m/s, cut-out {curve.cut_out:.1f} m/s")
    verified_in_range = all(p.verified for p in curve.points
                            if curve.cut_in <= p.wind_speed_reference <= curve.cut_out)
    print(f"every point from cut-in to cut-out verified: {verified_in_range}")


if __name__ == "__main__":
    main()
