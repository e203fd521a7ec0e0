"""Benchmark of the quasi-steady model on a preset: seconds for the whole default curve (and per
wind speed), its AEP, and its ratio to the recorded optimal-control curve.

Run: python benchmarks/quasi_steady.py [--preset ap2]
Goal (issue 22): a curve and its AEP in <= 10 s (measured 5.4 s on 2026-12-21, 12.6 s before the
exact derivatives of 0.8.0: docs/tuning.md).
Baseline: the optimal-control curve of the record (benchmarks/records/power_curve.json): its
seconds and AEP.
"""

import argparse
import csv
import json
import time
from pathlib import Path

from awesopt import iec_class, load_preset
from awesopt.curve.grid import default_wind_speeds
from awesopt.energy.quasi_steady import assess_quasi_steady
from awesopt.model.units import MWH
from awesopt.runtime import limit_blas_threads

RECORDS = Path(__file__).parent / "records"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="ap2")
    args = parser.parse_args()
    config = load_preset(args.preset)
    record = json.loads((RECORDS / "power_curve.json").read_text())
    with (RECORDS / f"power_curve_{args.preset}.csv").open() as f:
        ocp = {float(r["wind_speed_reference_m_s"]): float(r["average_power_electrical_W"])
               for r in csv.DictReader(f) if r["status"] == "verified"}
    start = time.perf_counter()
    result = assess_quasi_steady(config, [iec_class("I")], default_wind_speeds())
    seconds = time.perf_counter() - start
    aep = result.yields[0].annual_energy / MWH
    print(f"quasi-steady curve of {args.preset}: {len(result.cycles)} wind speeds in {seconds:.1f} s "
          f"(goal 10 s; ratio to the optimal-control curve's {record['seconds']:.0f} s: "
          f"{record['seconds'] / seconds:.0f}x); AEP class 1A {aep:.2f} MWh "
          f"(optimal control {record['aep_class_I_MWh']:.2f}: "
          f"{record['aep_class_I_MWh'] / aep:.3f} of it)")
    print("wind [m/s]  quasi-steady [kW]  optimal control / quasi-steady")
    for c in result.cycles:
        w = c.wind_speed_reference
        ratio = f"{ocp[w] / c.average_power:.3f}" if c.feasible and w in ocp else "--"
        power = f"{c.average_power / 1e3:8.3f}" if c.feasible else "      --"
        print(f"  {w:5.2f}     {power}           {ratio}")


if __name__ == "__main__":
    limit_blas_threads()
    main()
