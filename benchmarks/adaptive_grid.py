"""The adaptive grid's rule replayed on a solved curve, solving nothing: from the curve's 1 m/s
points, the infill's rule (awesopt.curve.sweep.intervals_to_fill, with the estimate of
awesopt.energy.aep.relative_interval_errors for IEC classes I and II) picks midpoints round by
round, and the curve's own point at each midpoint stands in for its solve. For each tolerance:
the points used, the rounds, the estimate left, and the AEP's difference from the whole curve's
(read the same way, by the shape-preserving cubic) and from its linear reading.

Run: python benchmarks/adaptive_grid.py [--curve tests/data/ap2_power_curve_half_m_s.csv]
The curve's grid bounds the replay: midpoints finer than its step are not available.
"""

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from awesopt.curve.policy import SweepPolicy
from awesopt.curve.csv_reader import read_power_curve
from awesopt.curve.infill import intervals_to_fill
from awesopt.energy import wind_resource
from awesopt.energy.aep import annual_energy, relative_interval_errors

REFERENCE = Path(__file__).parents[1] / "tests" / "data" / "ap2_power_curve_half_m_s.csv"


def replay(curve: dict, policy: SweepPolicy, errors):
    """The infill's rounds on ``curve``: (speeds used, rounds run)."""
    speeds = sorted(w for w in curve if abs(w - round(w)) < 1e-9 or w == max(curve))
    for number in range(policy.infill_rounds + 1):
        w = np.array(speeds)
        p = np.array([curve[v] for v in speeds])
        mids = [round(0.5 * (w[i] + w[i + 1]), 2) for i in intervals_to_fill(w, p, errors, policy)]
        mids = [m for m in mids if m in curve]
        if not mids or number == policy.infill_rounds:
            return speeds, number
        speeds = sorted(speeds + mids)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--curve", default=str(REFERENCE))
    args = parser.parse_args()
    curve = dict(zip(*read_power_curve(args.curve)))
    classes = [wind_resource.iec_class(c) for c in ("I", "II")]
    errors = relative_interval_errors(classes)
    w_all = np.array(sorted(curve))
    p_all = np.array([curve[v] for v in w_all])
    whole = [annual_energy(w_all, p_all, r) for r in classes]
    print(f"whole curve: {w_all.size} points; AEP I {whole[0] / 3.6e9:.3f} MWh, "
          f"II {whole[1] / 3.6e9:.3f} MWh (cubic)")
    print(f"{'tolerance':>10} {'points':>6} {'rounds':>6} {'estimate':>9} {'AEP I':>9} "
          f"{'AEP II':>9} {'I linear':>9}  midpoints")
    for tolerance in (None, 2e-3, 1e-3, 5e-4, 2e-4):
        policy = replace(SweepPolicy(), grid_tolerance=tolerance or 1.0,
                         infill_rounds=0 if tolerance is None else SweepPolicy().infill_rounds)
        speeds, rounds = replay(curve, policy, errors)
        w = np.array(speeds)
        p = np.array([curve[v] for v in speeds])
        diff = [annual_energy(w, p, r) / a - 1 for r, a in zip(classes, whole)]
        linear = annual_energy(w, p, classes[0], "linear") / whole[0] - 1
        added = ", ".join(f"{v:g}" for v in speeds if abs(v - round(v)) > 1e-9)
        print(f"{'1 m/s only' if tolerance is None else f'{tolerance:g}':>10} {w.size:6d} "
              f"{rounds:6d} {100 * errors(w, p).sum():8.3f}% {100 * diff[0]:+8.3f}% "
              f"{100 * diff[1]:+8.3f}% {100 * linear:+8.3f}%  {added}")


if __name__ == "__main__":
    main()
