#!/usr/bin/env python3
"""Time per step against the number of bodies: this engine (`suspension-fmu mbs run`) and Exudyn
side by side, on chains of n parallel four-bar loops (2n + 1 bodies, n closed loops; see
bench/four_bar_chain.py), released from rest at 60 degrees from hanging (no singular position).

Both run 1 s at the same step h = 1 ms (and this engine also at 4 ms, where it is still far more
accurate than Exudyn at 1 ms: the time per simulated second at matched or better accuracy): this engine RK4 + projection (its mechanism file in 3D,
five equations per revolute joint, three of them redundant per loop), Exudyn generalised-alpha
with its sparse solver on planar bodies and planar revolute joints (python/exudyn_reference/
planar.py, two equations per joint). Timed: this engine's stepping as `mbs run` reports it, and
Exudyn's SolveDynamic. Accuracy: the largest error of the crank angle against the exact motion
(the one-degree-of-freedom pendulum, RK4 at 1e-5 s). The runs alternate, best of --repeat.

    .venv/bin/python bench/scaling_four_bar_chain.py [--loops 1 2 5 10 20 40 80] [--repeat 3]

Prints a Markdown table. Needs `cargo build --release` first.
"""
from __future__ import annotations

import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "bench"))

import numpy as np  # noqa: E402

import four_bar_chain as fb  # noqa: E402
from exudyn_reference import planar  # noqa: E402

THETA0_DEG = -30.0
T_END, H, OUT_DT = 1.0, 1e-3, 1e-2


def wrap(x):
    return np.angle(np.exp(1j * np.asarray(x)))


def run_engine(binary: Path, path: Path, csv: Path, h: float = H):
    out = subprocess.run([str(binary), "mbs", "run", str(path), "--t-end", str(T_END),
                          "--output-interval", str(OUT_DT), "--out", str(csv),
                          "--set", f"solver.max_step={h}"],
                         check=True, capture_output=True, text=True).stdout
    us = float(re.search(r"\(([0-9.]+) us per step\)", out).group(1))
    header = csv.open().readline().strip().split(",")
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    return us, data[:, 0], data[:, header.index("crank0.rz")]


def run_exudyn(path: Path):
    r = planar.simulate(path, T_END, H, OUT_DT, bodies=["crank0"])
    return 1e6 * r["wall_time"] / r["steps"], r["time"], r["angle"]["crank0"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loops", type=int, nargs="+", default=[1, 2, 5, 10, 20, 40, 80])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--binary", type=Path, default=ROOT / "target/release/suspension-fmu")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in a.loops:
            path = Path(tmp) / f"chain_{n}.json"
            path.write_text(__import__("json").dumps(fb.mechanism(n, THETA0_DEG, 0.0, H)))
            times = np.arange(0.0, T_END + OUT_DT / 2, OUT_DT)
            exact = np.array(fb.exact_angle(n, math.radians(THETA0_DEG), 0.0, times))
            best_e, best_x, best_4 = math.inf, math.inf, math.inf
            for _ in range(a.repeat):
                us, t, th = run_engine(a.binary, path, Path(tmp) / "out.csv")
                err_e = float(np.max(np.abs(wrap(th - np.interp(t, times, exact)))))
                best_e = min(best_e, us)
                us, t, th = run_engine(a.binary, path, Path(tmp) / "out.csv", 4 * H)
                err_4 = float(np.max(np.abs(wrap(th - np.interp(t, times, exact)))))
                best_4 = min(best_4, us / 4)
                us, t, th = run_exudyn(path)
                err_x = float(np.max(np.abs(wrap(th - np.interp(t, times, exact)))))
                best_x = min(best_x, us)
            rows.append((n, 2 * n + 1, 5 * (3 * n + 1), best_e, err_e, best_x, err_x, best_4, err_4))
            print(f"loops {n}: {2 * n + 1} bodies, engine {best_e:.1f} us/step (error {err_e:.2e} rad), "
                  f"Exudyn {best_x:.1f} us/step (error {err_x:.2e} rad)", file=sys.stderr)
    print("| loops | bodies | equations (this engine) | this engine, 1 ms [us/step] | error [rad] | "
          "Exudyn, 1 ms [us/step] | error [rad] | Exudyn / this, 1 ms | this engine, 4 ms "
          "[us per simulated ms] | error [rad] | Exudyn 1 ms / this 4 ms |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n, nb, nc, te, ee, tx, ex, t4, e4 in rows:
        print(f"| {n} | {nb} | {nc} | {te:.1f} | {ee:.1e} | {tx:.1f} | {ex:.1e} | {tx / te:.1f} "
              f"| {t4:.1f} | {e4:.1e} | {tx / t4:.1f} |")


if __name__ == "__main__":
    main()
