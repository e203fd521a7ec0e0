"""Fault benchmark: a real sweep (``awesopt power-curve`` on the AP2, coarse grid) stopped at
random moments by SIGKILL, SIGINT (Ctrl-C) or SIGTERM to its whole process group, with 1 and 2
worker processes in turn, and resumed, again and again. The resumed curve must equal an
uninterrupted run's to the last bit, no finished point may ever be lost, and an interrupt
(SIGINT, SIGTERM) must end the command within seconds with its one line and exit status 130 or
143.

Run: python benchmarks/kill_resume.py [--kills 30] [--seed 1] [--speeds 9.5 10.5 0.5]
         [--signals KILL INT TERM]
It prints each stop (signal, workers, exit status, seconds from the signal to the exit), the points
lost and whether every final curve matched. The test suite runs the same harness
(tests/test_store.py).
"""

import argparse
import csv
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The line an interrupted command ends with.
INTERRUPTED = "awesopt: interrupted; rerun the same command to resume"


def saved_points(store: Path) -> set[tuple[str, float]]:
    """(section, wind speed) of each record in the store (each record must parse)."""
    return {(p.parent.parent.name, json.loads(p.read_text())["point"]["wind_speed_reference"])
            for p in store.glob("*/*/w_*/point.json")}


def curve_rows(out: Path) -> list[list[str]]:
    """The rows of ``power_curve.csv`` without its wall-time column (all else is deterministic)."""
    with open(out / "power_curve.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    drop = rows[0].index("solve_time_s")
    return [row[:drop] + row[drop + 1:] for row in rows]


def interrupt_and_resume(folder: Path, kills: int, seed: int, speeds, intervals: int = 30,
                         signals=("KILL", "INT", "TERM"), workers=(1, 2)) -> dict:
    """Stop sweeps at random moments until exactly ``kills`` stops have landed, resuming each
    until it finishes (then starting over in an empty folder); compare every final curve with an
    uninterrupted run (with the last of ``workers``: the curve is the same for any number).
    Stop k sends ``signals[k % len(signals)]`` to the command's whole process group (its worker
    processes too), and the run it stops has ``workers[k % len(workers)]`` processes: with three
    signals and two worker counts, 6 stops try every pair.

    Returns
    -------
    dict with ``kills``, ``runs``, ``sequences``, ``lost`` (finished points missing after a
    stop), ``identical`` (every final curve equal to the reference), ``corrupt`` (runs that
    reported a corrupt point), ``stops`` (per stop: signal, workers, exit status, seconds from
    the signal to the exit, its last line of stderr, whether it printed a traceback) and
    ``reference_seconds``.
    """
    folder = Path(folder)
    start, stop, step = speeds
    src = Path(__file__).resolve().parent.parent / "src"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(src), os.environ.get("PYTHONPATH", "")])}

    def launch(out, n):
        command = [sys.executable, "-m", "awesopt.cli", "power-curve", "--wind-speeds",
                   str(start), str(stop), str(step), "--intervals", str(intervals),
                   "--workers", str(n), "--out", str(out), "--no-plots"]
        return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True, start_new_session=True, env=env)

    def finish(process):
        _, err = process.communicate(timeout=900)
        if process.returncode != 0:
            raise RuntimeError(f"a sweep failed:\n{err}")
        return err

    t0 = time.perf_counter()
    finish(launch(folder / "reference", workers[-1]))
    full = time.perf_counter() - t0
    expected = curve_rows(folder / "reference")
    rng = random.Random(seed)
    stats = {"kills": 0, "runs": 1, "sequences": 0, "lost": 0, "identical": True, "corrupt": 0,
             "stops": [], "reference_seconds": full}
    while stats["kills"] < kills:
        out = folder / f"stopped-{stats['sequences']}"
        stats["sequences"] += 1
        while True:
            before = saved_points(out / "points")
            n = workers[stats["kills"] % len(workers)]
            process = launch(out, n)
            stats["runs"] += 1
            if stats["kills"] >= kills:                # enough stops: this run finishes
                break
            time.sleep(rng.uniform(0.3, full))
            if process.poll() is not None:
                break
            name = signals[stats["kills"] % len(signals)]
            sent = time.perf_counter()
            os.killpg(process.pid, getattr(signal, f"SIG{name}"))
            _, err = process.communicate(timeout=120)
            lines = err.strip().splitlines()
            stats["stops"].append({"signal": name, "workers": n, "status": process.returncode,
                                   "seconds": time.perf_counter() - sent,
                                   "last_line": lines[-1] if lines else "",
                                   "said": err.count(INTERRUPTED),
                                   "traceback": "Traceback" in err})
            stats["kills"] += 1
            stats["lost"] += len(before - saved_points(out / "points"))
        err = finish(process)
        stats["identical"] &= curve_rows(out) == expected
        stats["corrupt"] += "solved again" in err
    return stats


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--kills", type=int, default=30)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--speeds", type=float, nargs=3, default=[9.5, 10.5, 0.5],
                        metavar=("START", "STOP", "STEP"))
    parser.add_argument("--intervals", type=int, default=30)
    parser.add_argument("--signals", nargs="+", default=["KILL", "INT", "TERM"])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="awesopt-kill-") as folder:
        stats = interrupt_and_resume(Path(folder), args.kills, args.seed, args.speeds,
                                     args.intervals, tuple(args.signals))
    for s in stats["stops"]:
        print(f"SIG{s['signal']:<5} workers {s['workers']}  exit {s['status']:4d}  "
              f"stopped in {s['seconds']:5.2f} s  {s['last_line']!r}"
              + ("  TRACEBACK" if s["traceback"] else ""))
    print(f"{stats['kills']} stops over {stats['runs']} runs in {stats['sequences']} sequences; "
          f"finished points lost: {stats['lost']}; runs that found a corrupt point: "
          f"{stats['corrupt']}; every resumed curve identical to the uninterrupted one "
          f"({stats['reference_seconds']:.1f} s): {stats['identical']}")


if __name__ == "__main__":
    main()
