"""DoubleWishbone FMU against the Exudyn reference: the cases, the compared signals and their
tolerances, the runs and the error measure, shared by ``test_double_wishbone_exudyn.py`` (the
road cases) and ``test_double_wishbone_variants.py`` (parameter variations, the static start).

A case is a road, a duration and the FMU's start values (FMU names). The Exudyn model takes its
parameters from those same start values (``exudyn_reference.fmu.reference_arguments``: the
masses, spring, damper and tyre of ``Params``, ``joint_a`` applied to the joint at a of
``double_a_arm.json``, the file the FMU is built from, and ``tyre_liftoff``), never from the
FMU's outputs, and starts from its own static equilibrium (Exudyn's static solver on the road
height at t = 0).

Error measure: e = RMS(fmu - exudyn) / RMS(exudyn - static), relative to the *dynamic part* of
the signal; the static value is the signal at Exudyn's static equilibrium of the same parameters
(``exudyn_reference.static_equilibrium``; 0 for a1, v1 and damper_force).

Tolerances (``TOLERANCE``), against what the two methods deliver (the reference's step is
converged to 0.03 % of every signal, ``test_exudyn_step_size_converged``; the rest is the FMU's
road hold inside its 1 ms communication step and its own integration error):

* a1, tyre_force 0.5 % (the acceptance criterion); measured at most 0.32 % (iso_C tyre force);
* z1, z_wheel, spring_force, damper_force 1 % (as before; measured at most 0.06 %);
* v1, travel, spring_length 0.1 %: integrated, smooth quantities, five to ten times closer
  than the accelerations; measured at most 0.042 % (the Nt = 2000 variant on the 10 Hz sine),
  0.02 % on the road cases;
* the y and z components of the fifteen joint reactions 1 %: each is a linear combination of
  the applied forces (tyre, spring, damper, gravity) and the bodies' inertia forces, so it
  carries the tyre force's error, amplified where it is the small difference of large loads:
  reaction_J1_y (28 N RMS on iso_C, the difference of J2_y and J5_y of 125 and 225 N) reaches
  0.42 %, every other component at most 0.18 %. A sign error makes the error 200 % or more of the
  signal's dynamic part (its static part is thousands of newtons); reporting J5 in the lower
  arm's turning frame instead of global axes errs by its 0.1 rad swing times 4 kN;
* the x components (out of the linkage's plane) and J1's z component (its free axis) are
  exactly 0 in Exudyn and in the FMU on these planar runs: |fmu - exudyn| < 1e-6 N (a sign or
  frame error of these components cannot show);
* constraint_violation <= 1e-8 (as before);
* velocity_violation: Exudyn has no such output, and the FMU's outputs do not carry the bodies'
  velocities its constraints act on; the check is the bound the engine promises: its velocity
  projection runs until |Phi_q v - nu|_2 <= projection_tolerance = 1e-10
  (src/mbs/system/projection.rs), so every sample must be <= 1e-10 (measured: up to 1.0e-10).

Deliberate mutations of the FMU (reverted) that these checks caught: reaction_J5_y's sign
flipped (error 3.7 to 23 times the signal's dynamic RMS in every case, and every static start);
the velocity projection skipped (velocity_violation up to 3.9e-6 m/s); m3 used 1 % high
(tyre_force 0.69 to 1.6 % in every case against the 0.5 % limit, travel and spring_length up to
0.87 %, and every static start's positions and forces); Nt left at its default (the Nt_2000
variant: a1 and tyre_force 43 %).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

import exudyn_reference as er  # noqa: E402
from exudyn_reference.fmu import (FMU_OUTPUTS, REACTION_OUTPUTS, default_fmu_path,  # noqa: E402
                                  reference_arguments, run_fmu)

RESULTS = ROOT / "results"
CSV_PATH = RESULTS / "double_wishbone_vs_exudyn.csv"
FMU_PATH = default_fmu_path()


@dataclass(frozen=True)
class Case:
    road: str
    t_end: float
    start_values: tuple = ()     # the FMU's start values (FMU names), as sorted items

    @property
    def fmu_start_values(self) -> dict:
        return dict(self.start_values)

    def nominal(self) -> "Case":
        return Case(self.road, self.t_end)


def case(road, t_end, **start_values) -> Case:
    return Case(road, t_end, tuple(sorted(start_values.items())))


#: reaction components that are exactly zero: out of the linkage's plane (x), and along J1's
#: free axis (the chassis slides along z)
ZERO_REACTIONS = tuple(r for r in REACTION_OUTPUTS if r.endswith("_x")) + ("reaction_J1_z",)
TOLERANCE = {"a1": 5e-3, "tyre_force": 5e-3,
             "z1": 1e-2, "z_wheel": 1e-2, "spring_force": 1e-2, "damper_force": 1e-2,
             "v1": 1e-3, "travel": 1e-3, "spring_length": 1e-3,
             **{r: 1e-2 for r in REACTION_OUTPUTS if r not in ZERO_REACTIONS}}
LIMIT_ZERO_REACTION = 1e-6       # N, max |fmu - exudyn| of ZERO_REACTIONS
LIMIT_CONSTRAINT = 1e-8          # m
LIMIT_VELOCITY_VIOLATION = 1e-10  # m/s: the engine's projection tolerance
OUTPUTS = FMU_OUTPUTS + ["velocity_violation"] + REACTION_OUTPUTS


def require_fmu():
    if not FMU_PATH.is_file():
        pytest.fail(f"FMU not found: {FMU_PATH}. Build it first: "
                    f"cd {ROOT} && cargo run --release -- pack  "
                    f"(or set DOUBLE_WISHBONE_FMU=/path/to/DoubleWishbone.fmu)", pytrace=False)


@lru_cache(maxsize=None)
def static_values(c: Case) -> dict:
    """Every compared signal at Exudyn's static equilibrium of the case's parameters."""
    s = er.static_equilibrium(**reference_arguments(c.fmu_start_values))
    return {"a1": 0.0, "v1": 0.0, "damper_force": 0.0, "tyre_force": s.tyre_force, "z1": s.z1,
            "z_wheel": s.z_wheel, "spring_force": s.spring_force,
            "spring_length": s.spring_length, "travel": s.travel, **s.reactions}


@lru_cache(maxsize=None)
def exudyn_run(c: Case) -> dict:
    return er.simulate(c.road, c.t_end, er.REFERENCE_STEP, initial="static", reactions=True,
                       **reference_arguments(c.fmu_start_values))


def fmu_run(c: Case):
    """(FMU result on the 1 ms grid, wall time of simulate_fmu)."""
    require_fmu()
    return run_fmu(c.road, c.t_end, fmu_path=FMU_PATH, outputs=OUTPUTS,
                   fmu_start_values=c.fmu_start_values)


def compare(name: str, c: Case, fmu_res, ref=None) -> list[dict]:
    """One row per compared signal: the FMU result against ``ref`` (default: the Exudyn run of
    the case), with the error, the limit and whether it passed."""
    ref = exudyn_run(c) if ref is None else ref
    static = static_values(c)
    t = np.asarray(fmu_res["time"], float)
    if t.size != ref["time"].size or np.abs(t - ref["time"]).max() > 1e-9:
        pytest.fail(f"{name}: FMU time grid ({t.size} samples, {t[0]}..{t[-1]}) differs from "
                    f"the 1 ms reference grid ({ref['time'].size} samples)")
    rows = []
    for k, limit in TOLERANCE.items():
        f = np.asarray(fmu_res[k], float)
        e = er.relative_rms_error(f, ref[k], static=static[k])
        rows.append({"case": name, "signal": k, "measure": "rel_rms_dynamic", "error": e,
                     "limit": limit, "rms_error": er.rms(f - ref[k]),
                     "rms_dynamic_ref": er.rms(ref[k] - static[k]), "static_value": static[k],
                     "max_abs_error": float(np.abs(f - ref[k]).max())})
    for k in ZERO_REACTIONS:
        d = float(np.abs(np.asarray(fmu_res[k], float) - ref[k]).max())
        rows.append({"case": name, "signal": k, "measure": "max_abs", "error": d,
                     "limit": LIMIT_ZERO_REACTION, "max_abs_error": d})
    for k, limit in (("constraint_violation", LIMIT_CONSTRAINT),
                     ("velocity_violation", LIMIT_VELOCITY_VIOLATION)):
        v = float(np.abs(np.asarray(fmu_res[k], float)).max())
        rows.append({"case": name, "signal": k, "measure": "max", "error": v, "limit": limit,
                     "max_abs_error": v})
    for r in rows:
        # the velocity violation's bound is inclusive (the projection stops at <= tolerance)
        r["passed"] = bool(r["error"] <= r["limit"] if r["signal"] == "velocity_violation"
                           else r["error"] < r["limit"])
    return rows


def run_and_compare(name: str, c: Case, plot_it: bool = True):
    """Runs the FMU and Exudyn on the case, prints, writes (and plots) the comparison; returns
    (rows, FMU result, Exudyn result)."""
    res, wall = fmu_run(c)
    ref = exudyn_run(c)
    rows = compare(name, c, res, ref)
    print_table(f"{name} {c.fmu_start_values}", rows)
    print(f"  FMU wall time (simulate_fmu) {wall:.3f} s, Exudyn {ref['wall_time']:.3f} s")
    write_rows(name, rows)
    if plot_it:
        plot(name, ref["time"], res, ref)
    return rows, res, ref


def print_table(name, rows):
    print(f"\n{name}: FMU vs Exudyn")
    print(f"  {'signal':22s} {'error':>14s} {'limit':>10s} {'max |err|':>12s}")
    for r in rows:
        rel = r["measure"] == "rel_rms_dynamic"
        err = f"{100 * r['error']:.4f} %" if rel else f"{r['error']:.3e}"
        lim = f"{100 * r['limit']:.2g} %" if rel else f"{r['limit']:.0e}"
        print(f"  {r['signal']:22s} {err:>14s} {lim:>10s} {r['max_abs_error']:12.4e}"
              + ("" if r["passed"] else "  FAIL"))


def failures(rows) -> str:
    return "; ".join(f"{r['signal']} {r['error']:.3e} (limit {r['limit']:.0e}, "
                     f"{r['measure']})" for r in rows if not r["passed"])


def write_rows(name, rows):
    import pandas as pd

    RESULTS.mkdir(parents=True, exist_ok=True)
    df_new = pd.DataFrame(rows)
    if CSV_PATH.exists():
        try:
            old = pd.read_csv(CSV_PATH)
            old = old[old["case"] != name]
            df_new = pd.concat([old, df_new], ignore_index=True)
        except Exception:
            pass
    df_new.to_csv(CSV_PATH, index=False)


def plot(name, t, fmu, ref):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    RESULTS.mkdir(parents=True, exist_ok=True)
    keys = ("z1", "z_wheel", "a1", "spring_force", "tyre_force", "reaction_J4_z",
            "reaction_J5_y", "constraint_violation")
    fig, axs = plt.subplots(len(keys), 2, figsize=(12, 2.2 * len(keys)), sharex=True)
    for i, k in enumerate(keys):
        axs[i, 0].plot(t, ref[k], "k-", lw=1.2, label="Exudyn")
        axs[i, 0].plot(t, fmu[k], "r--", lw=1.0, label="FMU")
        axs[i, 0].set_ylabel(k)
        axs[i, 1].plot(t, np.asarray(fmu[k]) - np.asarray(ref[k]), "b-", lw=0.8)
        axs[i, 1].set_ylabel("FMU - Exudyn")
        axs[i, 0].grid(True)
        axs[i, 1].grid(True)
    axs[0, 0].legend(loc="best")
    axs[-1, 0].set_xlabel("t [s]")
    axs[-1, 1].set_xlabel("t [s]")
    fig.suptitle(f"DoubleWishbone FMU vs Exudyn reference: {name}")
    fig.tight_layout()
    fig.savefig(RESULTS / f"double_wishbone_vs_exudyn_{name}.png", dpi=90)
    plt.close(fig)
