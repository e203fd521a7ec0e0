"""The gap to the paper (issue 21): which of the other explanations could put the `ap2` curve on
PC2017 Fig. 8 below rated, estimated with the quasi-steady model (no optimal-control solve).

For each explanation (tether drag, the angle-of-attack bound of the paper's own toolbox, the air
density, the generator's efficiency, and, for comparison, the wind law's reference height) it
solves the quasi-steady curve of the changed configuration and scales it, speed by speed, by
the recorded ratio of the optimal-control curve to the quasi-steady one of `ap2` itself:

    P_est(w) = P_qsm,changed(w) * P_ocp,ap2(w) / P_qsm,ap2(w).

It prints, per case, the mean and the largest |P_est - Fig. 8| and the mean signed difference
over Fig. 8's points from 2.5 to 9 m/s, and the class 1A AEP of the estimated curve (Table I:
58.3 MWh). Then, per explanation, the value that would close the gap below rated (mean signed
difference zero, by bisection), to be judged against what is physically possible. An estimate
is enough to rule an explanation out where even its extreme value leaves the gap open.

Run: python benchmarks/gap_explanations.py
"""

import math
import time
from pathlib import Path

import numpy as np

from awesopt import iec_class, load_preset
from awesopt.config import override
from awesopt.curve.grid import default_wind_speeds
from awesopt.curve.csv_reader import read_power_curve
from awesopt.data import paper_power_curve
from awesopt.energy.aep import energy_yield
from awesopt.model.units import MWH
from awesopt.qsm.cycle import optimal_curve

#: The ap2 curve on the 0.5 m/s grid (0.3.0; tests/data/README.md), on which the gap study's
#: figures were measured; the record in benchmarks/records/ is the latest (adaptive) curve.
CURVE = Path(__file__).parents[1] / "tests" / "data" / "ap2_power_curve_half_m_s.csv"
#: Fig. 8's points compared: below rated, where the gap is (issue 21).
BELOW_RATED = (2.5, 9.0)
DEG = math.pi / 180.0
#: (explanation, dotted path, values tried, bracket for the value that closes the gap); the
#: base values are ap2's: C_DN 1.2, d 2.5 mm, alpha_max 22 deg, rho 1.225, eta 0.94, h_ref 10 m.
CASES = (
    ("tether drag: C_DN x2", "tether.drag_coefficient", (2.4,), None),
    ("tether drag: C_DN x4 (all of l, not eq. 19's l/4)", "tether.drag_coefficient", (4.8,),
     (1.2, 40.0)),
    ("tether: d = 2.0 mm (Energy2019)", "tether.diameter", (0.002,), None),
    ("alpha_max 9.2 deg (Ampyx2017 toolbox)", "envelope.alpha_max", (9.2 * DEG,), (2.0 * DEG, 22 * DEG)),
    ("alpha_max 9 deg (Energy2019)", "envelope.alpha_max", (9.0 * DEG,), None),
    ("rho 1.207 (ISA at 150 m)", "site.air_density", (1.207,), None),
    ("rho 1.112 (ISA at 1000 m)", "site.air_density", (1.112,), (0.3, 1.225)),
    ("eta 0.85", "ground_station.efficiency", (0.85,), None),
    ("eta 0.70", "ground_station.efficiency", (0.70,), (0.2, 0.94)),
    ("h_ref 43.9 m (the fitted wind scale)", "site.reference_height", (43.9,), (10.0, 200.0)),
)


def recorded_ocp() -> dict[float, float]:
    return dict(zip(*read_power_curve(CURVE)))


def qsm_power(config, speeds) -> np.ndarray:
    return np.array([c.average_power if c.feasible else math.nan
                     for c in optimal_curve(config.system, speeds)])


def main():
    base = load_preset("ap2")
    ocp = recorded_ocp()
    speeds = np.array([w for w in default_wind_speeds() if w in ocp])
    fig_w, fig_p = paper_power_curve()
    below = (fig_w >= BELOW_RATED[0]) & (fig_w <= BELOW_RATED[1])
    fig8 = dict(zip(fig_w[below], fig_p[below]))
    start = time.perf_counter()
    q_base = qsm_power(base, speeds)
    ratio = np.array([ocp[w] for w in speeds]) / q_base
    at = np.isin(speeds, list(fig8))
    reference = np.array([fig8[w] for w in speeds[at]])

    def estimate(config, where=slice(None)):
        return qsm_power(config, speeds[where]) * ratio[where]

    def signed_gap(config):
        return float(np.nanmean(estimate(config, at) - reference))

    def row(name, config):
        est = estimate(config)
        d = est[at] - reference
        ok = np.isfinite(est)
        aep = energy_yield(speeds[ok], est[ok], iec_class("I")).annual_energy / MWH
        print(f"{name:52s} {np.nanmean(np.abs(d)):8.0f} {np.nanmax(np.abs(d)):8.0f} "
              f"{np.nanmean(d):+9.0f} {aep:8.1f}", flush=True)

    print(f"Estimate: quasi-steady curve x recorded (optimal control / quasi-steady) of ap2; "
          f"Fig. 8 from {BELOW_RATED[0]:g} to {BELOW_RATED[1]:g} m/s ({at.sum()} points)")
    print(f"{'case':52s} {'mean|dP|':>8s} {'max|dP|':>8s} {'mean dP':>9s} {'AEP 1A':>8s}")
    print(f"{'':52s} {'[W]':>8s} {'[W]':>8s} {'[W]':>9s} {'[MWh]':>8s}")
    row("ap2 (the recorded optimal-control curve)", base)
    closing = []
    for name, path, values, bracket in CASES:
        for value in values:
            row(name, override(base, {path: value}))
        if bracket is not None:
            closing.append((name.split(":")[0].split(" (")[0], path, bracket))
    print("\nThe value that closes the gap below rated (mean signed difference 0, by bisection),"
          " and its curve:")
    for name, path, (lo, hi) in closing:
        g_lo, g_hi = (signed_gap(override(base, {path: v})) for v in (lo, hi))
        if g_lo * g_hi > 0:
            print(f"  {path:28s} none in [{lo:g}, {hi:g}] (mean dP {g_lo:+.0f} W and "
                  f"{g_hi:+.0f} W at the ends)")
            continue
        for _ in range(12):
            mid = 0.5 * (lo + hi)
            g_mid = signed_gap(override(base, {path: mid}))
            lo, hi, g_lo = (mid, hi, g_mid) if g_mid * g_lo > 0 else (lo, mid, g_lo)
        value = 0.5 * (lo + hi)
        shown = f"{value / DEG:.2f} deg" if "alpha" in path else f"{value:.4g}"
        row(f"  {path} = {shown}", override(base, {path: value}))
    print(f"\n({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
