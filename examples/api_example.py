"""awesopt's Python API on a small case: the optimal cycle at 10 m/s, a power curve on three
wind speeds from it, its AEP, the records as DataFrames and a figure (under a minute on 2
cores).

    python examples/api_example.py [OUT_FOLDER]
"""

import sys
from pathlib import Path

import awesopt
from awesopt import energy_yield, iec_class, solve_cycle, sweep
from awesopt.outputs.plots import save_power_curve_figure

out = Path(sys.argv[1] if len(sys.argv) > 1 else "api-example")
out.mkdir(parents=True, exist_ok=True)

config = awesopt.load_preset("ap2")                 # or awesopt.load("my.toml")

# one cycle: from the shipped curve's optimum at 10 m/s (seconds)
cycle = solve_cycle(config, 10.0)
print(cycle.status, f"{cycle.average_power / 1e3:.2f} kW")      # verified 10.29 kW
frame = cycle.to_frame()                            # time-indexed: tension_N, elevation_rad, ...
print(frame[["tension_N", "reel_speed_m_s"]].describe().loc[["min", "max"]])

# a power curve from that cycle: warm starts at 9.5, 10 and 10.5 m/s (without base=, and
# with base_search on, the family search's cold starts run too: minutes)
policy = awesopt.SweepPolicy(base_search=False)
curve = sweep(config, [9.5, 10.0, 10.5], base={10.0: cycle}, policy=policy,
              store=out / "points")
table = curve.to_frame()                            # a row per wind speed
print(table[["status", "average_power_electrical_W", "period_s"]])

# its energy at IEC class I, and the figure
w, p = curve.verified_curve()
print(energy_yield(w, p, iec_class("I")))           # AEP, capacity factor, households
print("figure:", save_power_curve_figure(curve, out / "power_curve.png"))
