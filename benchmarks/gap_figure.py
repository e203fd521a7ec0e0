"""The README's figure of the gap to the paper (issue 21): PC2017 Fig. 8 (digitized), the
recorded `ap2` curve, that curve on Fig. 8's wind axis (P_ap2(k w), k fitted below rated), and
the solved points of the studies' cases (examples/study-wind.toml, examples/study-tether.toml),
with the table of each case against Fig. 8 printed.

Run: python benchmarks/gap_figure.py --study study-wind study-tether --out docs/gap-to-pc2017.png
"""

import argparse
import csv
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from awesopt.curve.wind_scale import fit_wind_scale

from awesopt.curve.csv_reader import read_power_curve
from awesopt.data import paper_power_curve

#: The ap2 curve on the 0.5 m/s grid (0.3.0; tests/data/README.md), on which the gap study's
#: figures were measured; the record in benchmarks/records/ is the latest (adaptive) curve.
CURVE = Path(__file__).parents[1] / "tests" / "data" / "ap2_power_curve_half_m_s.csv"
#: Fig. 8's points of the fit and of the comparison below rated [m/s] (benchmarks/wind_scale.py).
BELOW_RATED = (2.5, 9.0)


def cases(folders) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each case's verified curve (cases/<NN-key>/power_curve.csv), as ``study/case name``: the
    name from row NN of the study's study.csv where it is written, else the folder's key."""
    found = {}
    for folder in folders:
        table = Path(folder) / "study.csv"
        names = []
        if table.exists():
            with table.open(newline="") as f:
                names = [row["case"] for row in csv.DictReader(f)]
        for path in sorted(Path(folder).glob("cases/*/power_curve.csv")):
            key = path.parent.name
            index = int(key.split("-", 1)[0])
            name = names[index] if index < len(names) else key
            found[f"{Path(folder).name}/{name}"] = read_power_curve(path)
    return found


def against_fig8(w, p, fig_w, fig_p, low, high):
    """Mean and largest |P - Fig. 8| [W] and the mean signed difference at the curve's speeds
    that Fig. 8 has between ``low`` and ``high``."""
    figure = dict(zip(np.round(fig_w, 2), fig_p))
    d = np.array([pw - figure[round(x, 2)] for x, pw in zip(w, p)
                  if low <= x <= high and round(x, 2) in figure])
    return (np.mean(np.abs(d)), np.max(np.abs(d)), np.mean(d)) if len(d) else (np.nan,) * 3


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--study", nargs="*", default=[])
    parser.add_argument("--out", default="docs/gap-to-pc2017.png")
    args = parser.parse_args()
    w, p = read_power_curve(CURVE)
    fig_w, fig_p = paper_power_curve()
    below = (fig_w >= BELOW_RATED[0]) & (fig_w <= BELOW_RATED[1])
    fit = fit_wind_scale(w, p, fig_w[below], fig_p[below])
    solved = cases(args.study)
    print(f"{'':48s} {'3 to 9 m/s (below rated)':^28s} {'3 to 20 m/s':^19s}")
    print(f"{'case':48s} {'mean|dP|':>9s} {'max|dP|':>8s} {'mean dP':>8s} "
          f"{'mean|dP|':>9s} {'max|dP|':>8s}   [W]")
    for name, (cw, cp) in {"ap2 (0.5 m/s, 0.3.0)": (w, p), **solved}.items():
        mean, largest, signed = against_fig8(cw, cp, fig_w, fig_p, 3.0, 9.0)
        whole, worst, _ = against_fig8(cw, cp, fig_w, fig_p, 3.0, 20.0)
        print(f"{name:48s} {mean:9.0f} {largest:8.0f} {signed:+8.0f} {whole:9.0f} {worst:8.0f}")
    folders = [Path(f).name for f in args.study] or [""]
    fig = Figure(figsize=(7.5, 3.6 * len(folders)))
    axes = np.atleast_1d(fig.subplots(len(folders), 1))
    for ax, folder in zip(axes, folders):
        ax.plot(fig_w, fig_p / 1e3, "--", color="0.3", lw=2, label="PC2017 Fig. 8 (digitized)")
        ax.plot(w, p / 1e3, "-", color="k", label="ap2 (eq. 1, wind measured at 10 m), solved")
        ax.plot(w / fit.scale, p / 1e3, "-", color="tab:blue", alpha=0.5, lw=3,
                label=f"ap2 on Fig. 8's axis: P(k w), k = {fit.scale:.3f}")
        markers = iter("osD^v<>")
        for name, (cw, cp) in solved.items():
            study, case = name.split("/", 1)
            if study != folder or case in ("base", "00-base"):
                continue
            ax.plot(cw, cp / 1e3, "-" + next(markers, "o"), ms=5, mfc="none", lw=0.8,
                    label=f"{case} (solved)")
        ax.set_title(folder or "ap2")
        ax.set_xlabel("wind speed at the reference height (10 m) [m/s]")
        ax.set_ylabel("average electrical power [kW]")
        ax.set_xlim(0, 25)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
