"""The gap to the paper as one number (issue 21): the wind scale k with P_fig8(w) = P_ap2(k w),
fitted to the digitized PC2017 Fig. 8 from the recorded ap2 curve (no solve), what the rescaled
curve gives against the paper (cut-in, plateau, cut-out, Table I's AEP and c_f), and the
reference height that eq. 1 maps k to.

Run: python benchmarks/wind_scale.py [--curve tests/data/ap2_power_curve_half_m_s.csv]
"""

import argparse
from pathlib import Path

import numpy as np

from awesopt import iec_class, load_preset
from awesopt.curve.wind_scale import fit_wind_scale
from awesopt.curve.csv_reader import read_power_curve
from awesopt.data import paper_power_curve
from awesopt.energy.aep import energy_yield
from awesopt.model.units import MWH

#: The ap2 curve on the 0.5 m/s grid (0.3.0; tests/data/README.md), on which the gap study's
#: figures were measured; the record in benchmarks/records/ is the latest (adaptive) curve.
CURVE = Path(__file__).parents[1] / "tests" / "data" / "ap2_power_curve_half_m_s.csv"
#: PC2017 Table I and Fig. 8 (AP2.md): class 1A AEP [MWh] and c_f, class 2A AEP [MWh], net
#: cut-in [m/s], plateau [kW], cut-out [m/s].
PAPER = {"aep_1A": 58.3, "cf_1A": 0.646, "aep_2A": 49.0, "cut_in": 2.7, "plateau": (10.2, 10.3),
         "cut_out": 22.4}
#: The fits: Fig. 8's points from 2.5 m/s up to these speeds (below rated, then the whole curve).
RANGES = ((2.5, 9.0), (2.5, 10.0), (2.5, 11.0), (2.0, 22.4))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--curve", default=str(CURVE))
    args = parser.parse_args()
    w, p = read_power_curve(args.curve)
    fig_w, fig_p = paper_power_curve()
    site = load_preset("ap2").system.site
    print("Fig. 8 points     k       1/k    mean|dP| [W]  max|dP| [W]  points  h' of eq. 1 [m]")
    fits = {}
    for low, high in RANGES:
        chosen = (fig_w >= low) & (fig_w <= high)
        fit = fits[(low, high)] = fit_wind_scale(w, p, fig_w[chosen], fig_p[chosen], (0.5, 1.0))
        height = site.roughness_length * (site.reference_height / site.roughness_length) ** (
            1.0 / fit.scale)
        print(f"{low:4.1f} to {high:4.1f} m/s  {fit.scale:.4f}  {1 / fit.scale:.4f}  "
              f"{fit.mean_abs:12.0f}  {fit.max_abs:11.0f}  {fit.wind_speeds.size:6d}  "
              f"{height:8.1f}")
    k = fits[RANGES[0]].scale
    scaled = w / k                                 # P_ap2(k w) as a curve of w
    cut_in = float(np.interp(0.0, p[:10], scaled[:10]))
    print(f"\nthe ap2 curve on Fig. 8's axis (k = {k:.4f}): net cut-in {cut_in:.2f} m/s (paper "
          f"{PAPER['cut_in']}), maximum {p.max() / 1e3:.2f} kW (paper's plateau "
          f"{PAPER['plateau'][0]}-{PAPER['plateau'][1]} kW), last point {scaled.max():.1f} m/s "
          f"(paper's cut-out {PAPER['cut_out']})")
    for name, wind_class, mean, paper in (("1A", "I", 10.0, PAPER["aep_1A"]),
                                          ("2A", "II", 8.5, PAPER["aep_2A"]),
                                          ("2A at 8.0 m/s", "II", 8.0, PAPER["aep_2A"])):
        y = energy_yield(scaled, p, iec_class(wind_class, mean=mean))
        print(f"  AEP class {name}: {y.annual_energy / MWH:.1f} MWh (Table I {paper} MWh), "
              f"c_f {100 * y.capacity_factor:.1f} %"
              + (f" (Table I {100 * PAPER['cf_1A']:.1f} %)" if name == "1A" else ""))
    print(f"  (the ap2 curve itself: AEP 1A "
          f"{energy_yield(w, p, iec_class('I')).annual_energy / MWH:.1f} MWh)")


if __name__ == "__main__":
    main()
