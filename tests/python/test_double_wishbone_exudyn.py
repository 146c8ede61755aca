"""DoubleWishbone FMU vs the independent Exudyn reference (python/exudyn_reference).

Two groups of tests:

* ``test_exudyn_*``: checks of the Exudyn model (built from ``mechanisms/double_a_arm.json``) on
  its own against the analytic figures below (static balance, the planar linearisation) and the
  known behaviour of the paper's cylindrical joint. They need no FMU.
* ``test_fmu_*``: run ``fmu/DoubleWishbone.fmu`` through ``fmpy.simulate_fmu``
  (inputs z_road, dz_road as a structured array, 1 ms output and communication
  interval) and the Exudyn model on the same road. They FAIL (do not skip)
  when the FMU file is missing: build it with ``cargo run --release -- pack``.

Error measure: e = RMS(fmu - exudyn) / RMS(exudyn - static), i.e. relative to
the *dynamic part* of the signal. The static value is subtracted before taking
the signal RMS. Static values come from the static equilibrium of the same
parameters on a flat road: a1 -> 0, tyre_force -> (m1+m2+m3+m4) g, z1, z_wheel,
spring_force -> Exudyn static solution, damper_force -> 0. Limits: a1 and tyre_force < 0.5 %
(the acceptance criterion). z1, z_wheel, spring_force, damper_force < 1 % (checked, looser).
spring_force and damper_force are the coil spring's and the damper's tensions along S1-S4 (the
mechanism file's elements "spring" and "damper").
Also constraint_violation < 1e-8.

Outputs: results/double_wishbone_vs_exudyn_<case>.png (plots) and
results/double_wishbone_vs_exudyn.csv (one row per case and signal).

Run:  <venv>/bin/python -m pytest tests/python/test_double_wishbone_exudyn.py -v -s
      (-k exudyn for the FMU-free checks only)
"""
from __future__ import annotations

import os
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

import exudyn_reference as er  # noqa: E402
from exudyn_reference.fmu import run_fmu, default_fmu_path  # noqa: E402

RESULTS = ROOT / "results"
CSV_PATH = RESULTS / "double_wishbone_vs_exudyn.csv"

FMU_PATH = default_fmu_path()

# ---------------------------------------------------------------------------
# FMU comparison cases: name -> (road, duration [s], parameter overrides)
# ---------------------------------------------------------------------------
CASES = {
    "step": ("step", 3.0, {}),
    "sine_1Hz": ("sine_1Hz", 3.0, {}),
    "sine_10Hz": ("sine_10Hz", 2.0, {}),
    "iso_C": ("iso_C", 8.0, {}),
    "step_m1_500_Ks_60000": ("step", 3.0, {"m1": 500.0, "Ks": 60000.0}),
}
# Communication step per case (1 ms unless listed). The ISO class C road at 20 m/s has
# content up to 56 Hz: an FMU that followed z_road + dz_road (t - t_k) inside a 1 ms step
# would lose ~2 % of the tyre force to the input hold alone; DoubleWishbone adds the road's
# curvature estimated from the last three dz_road samples and stays within 0.3 % at 1 ms.
COMMUNICATION_STEP: dict[str, float] = {}
TOL_MAIN = 5e-3      # a1, tyre_force
TOL_OTHER = 1e-2     # z1, z_wheel, spring_force, damper_force
TOL_CONSTRAINT = 1e-8
COMPARED = ("a1", "tyre_force", "z1", "z_wheel", "spring_force", "damper_force")

# Analytic figures of the quarter car, from a hand calculation independent of Exudyn and of the
# Rust engine (the model's specification): static balance, and the exact Hessian of the potential
# in the two planar coordinates (chassis heave z1, lower-arm angle) with the mass matrix of the
# linkage in those coordinates.
TOTAL_MASS = 462.5                           # kg: 420 + 2 + 36 + 4.5
STATIC_TYRE_LOAD = 4537.125                  # N: total mass x 9.81
DESIGN_SPRING_LENGTH = 0.45276925690687087   # m: |S1 - S4| = sqrt(0.05^2 + 0.45^2)
SPRING_PRELOAD = 6421.276850321922           # N compression: Ks (L0 - L_design)
UNDAMPED_FREQUENCIES_HZ = (1.247005223295297, 13.76552578304789)   # heave, wheel hop


# ===========================================================================
# Exudyn-only checks
# ===========================================================================

def test_exudyn_static_loads_at_design():
    s = er.static_equilibrium()
    print(f"\nstatic: spring {s.spring_force:.6f} N (tension +), tyre {s.tyre_force:.6f} N, "
          f"max |q - q_design| {s.max_displacement:.3e}")
    assert s.spring_force == pytest.approx(-SPRING_PRELOAD, rel=1e-9)
    assert s.spring_force == pytest.approx(-6421.28, abs=0.01)
    assert s.tyre_force == pytest.approx(STATIC_TYRE_LOAD, rel=1e-9)
    assert s.tyre_force == pytest.approx(4537.125, abs=1e-6)
    # the design position is the static equilibrium: the static solver barely moves
    assert s.max_displacement < 1e-8
    assert s.spring_length == pytest.approx(DESIGN_SPRING_LENGTH, abs=1e-9)
    assert s.z_wheel == pytest.approx(0.31, abs=1e-9)


def test_exudyn_static_run_does_not_drift():
    r = er.simulate("static", 2.0)
    p = er.Params.from_mechanism()
    print(f"\nstatic run: max|z1-0.6| {np.abs(r['z1'] - 0.6).max():.2e} m, max|a1| "
          f"{np.abs(r['a1']).max():.2e} m/s2, tyre force range "
          f"{np.ptp(r['tyre_force']):.2e} N, max constraint violation "
          f"{r['constraint_violation'].max():.2e}")
    assert np.abs(r["z1"] - 0.6).max() < 1e-9
    assert np.abs(r["z_wheel"] - 0.31).max() < 1e-9
    assert np.abs(r["a1"]).max() < 1e-6
    assert np.abs(r["tyre_force"] - STATIC_TYRE_LOAD).max() < 1e-3
    assert np.abs(r["spring_force"] + SPRING_PRELOAD).max() < 1e-3
    assert r["constraint_violation"].max() < 1e-12
    assert p.m1 + p.m2 + p.m3 + p.m4 == pytest.approx(TOTAL_MASS)


def test_exudyn_natural_frequencies():
    """Constrained linearisation at the static equilibrium.

    ``method='full'`` (ComputeODE2Eigenvalues' null-space projection plus the
    geometric stiffness of the preloaded joints) must reproduce the analytic
    frequencies UNDAMPED_FREQUENCIES_HZ.
    Plain ``mbs.ComputeODE2Eigenvalues`` leaves the joint geometric stiffness
    out. It gives the figures quoted with the model's specification (42.7,
    62.5, 7497 s^-2, from another Exudyn model), so its
    heave mode is 0.9 % high (1.258 Hz).
    """
    full = er.eigenvalues(method="full")
    raw = er.eigenvalues(method="exudyn")
    f_full = np.sqrt(full) / (2 * np.pi)
    f_raw = np.sqrt(np.abs(raw)) / (2 * np.pi)
    print(f"\nfull linearisation  omega^2 {full}  f [Hz] {f_full}")
    print(f"ComputeODE2Eigenvalues omega^2 {raw}  f [Hz] {f_raw}")
    fn = UNDAMPED_FREQUENCIES_HZ
    assert len(full) == 3 and np.all(full > 0)
    # planar modes: heave and wheel hop, plus the knuckle spin mode (out of plane)
    assert f_full[0] == pytest.approx(fn[0], rel=1e-6)
    assert f_full[0] == pytest.approx(1.247, abs=5e-4)
    assert f_full[2] == pytest.approx(fn[1], rel=1e-6)
    assert f_full[2] == pytest.approx(13.77, abs=5e-3)
    # raw Exudyn eigen solver: reproduces the figures quoted with the specification
    assert raw == pytest.approx([42.7, 62.5, 7497.0], rel=2e-3)
    assert abs(f_raw[1] / fn[0] - 1) < 0.01 and abs(f_raw[2] / fn[1] - 1) < 0.01


def test_exudyn_cylindrical_joint_is_unstable():
    """Known instability: with the paper's cylindrical joint at a the corner is
    statically unstable. ComputeODE2Eigenvalues gives omega^2 = -532.65 (the
    figure quoted with the specification). The full linearisation gives -398.3, and the time-domain growth
    rate of a 1e-9 rad/s perturbation agrees with the full value
    (sigma^2 = 397.8 s^-2), so -398 is the physical value. Both are unstable."""
    raw = er.eigenvalues(joint_a="cylindrical", method="exudyn")
    full = er.eigenvalues(joint_a="cylindrical", method="full")
    sigma, t_1mrad, res = er.growth_rate("cylindrical")
    print(f"\ncylindrical: ComputeODE2Eigenvalues min omega^2 {raw[0]:.3f}, full {full[0]:.3f}, "
          f"time-domain sigma^2 {sigma**2:.2f} s^-2, 1 mrad/1 mm passed at t = {t_1mrad} s")
    assert raw[0] == pytest.approx(-532.65, abs=0.05)
    assert full[0] < -300
    assert np.sum(full < 0) == 1 and np.sum(raw < 0) == 1
    assert sigma is not None and sigma ** 2 == pytest.approx(-full[0], rel=0.02)
    assert t_1mrad is not None and t_1mrad < 1.2
    # revolute variant: the same perturbation stays bounded (stable, omega^2 > 0)
    sigma_r, t_r, res_r = er.growth_rate("revolute")
    assert t_r is None
    assert np.abs(res_r["knuckle_rot_z"]).max() < 1e-9


def test_exudyn_revolute_and_cylindrical_planar_runs_identical():
    """A planar run of the cylindrical variant stays exactly planar and equals
    the revolute variant (quoted with the specification: max |dz1| 8e-11 m on the
    step case)."""
    rr = er.simulate("step", 2.0, h=1e-3, joint_a="revolute")
    rc = er.simulate("step", 2.0, h=1e-3, joint_a="cylindrical")
    dz1 = np.abs(rr["z1"] - rc["z1"]).max()
    print(f"\nrevolute vs cylindrical step: max |dz1| = {dz1:.2e} m; cylindrical knuckle spin "
          f"{np.abs(rc['knuckle_rot_z']).max():.1e}, lower-arm x {np.abs(rc['lower_arm_x']).max():.1e}")
    assert dz1 < 1e-9
    assert np.abs(rc["knuckle_rot_z"]).max() == 0.0
    assert np.abs(rc["lower_arm_x"]).max() == 0.0


@pytest.mark.parametrize("case,t_end", [("step", 1.5), ("sine_10Hz", 1.0), ("iso_C", 2.0)])
def test_exudyn_step_size_converged(case, t_end):
    """Halving the reference step changes every output by < 0.05 % RMS (of its
    dynamic part)."""
    h = er.REFERENCE_STEP
    a = er.simulate(case, t_end, h)
    b = er.simulate(case, t_end, h / 2)
    errs = {k: er.relative_rms_error(a[k], b[k]) for k in COMPARED}
    print(f"\n{case}: h={h:g} vs h/2: " + ", ".join(f"{k} {100 * v:.4f} %" for k, v in errs.items()))
    assert max(errs.values()) < 5e-4


def test_exudyn_constraints_and_sign_conventions():
    """Step case: constraints hold, spring force is tension-positive, tyre
    force balances the weight at the end of the run, z1 rises by the step."""
    r = er.simulate("step", 3.0)
    p = er.Params.from_mechanism()
    assert r["constraint_violation"].max() < 1e-10
    assert np.all(r["spring_force"] < 0)          # the spring stays in compression
    Fs = p.Ks * (r["spring_length"] - p.L0)       # elastic part
    assert np.abs(Fs[0] - r["spring_force"][0]) < 1e-6
    assert r["tyre_force"][-1] == pytest.approx(STATIC_TYRE_LOAD, rel=2e-3)
    assert r["z1"][-1] - 0.6 == pytest.approx(0.05, rel=5e-3)   # still settling at 3 s
    assert r["z_wheel"][-1] - 0.31 == pytest.approx(0.05, rel=2e-3)


def test_exudyn_sine_10Hz_tyre_goes_negative():
    """Tyre lift-off: the bilateral tyre on the 10 Hz, 2 cm sine
    reaches about -582 N. The unilateral variant clips at 0."""
    r = er.simulate("sine_10Hz", 1.0)
    print(f"\nsine_10Hz bilateral min tyre force {r['tyre_force'].min():.1f} N")
    assert r["tyre_force"].min() == pytest.approx(-582.0, abs=10.0)
    r2 = er.simulate("sine_10Hz", 1.0, tyre_liftoff=True)
    assert r2["tyre_force"].min() == 0.0


def test_exudyn_road_inputs():
    t = np.linspace(0, 6, 60001)
    for case in er.ROAD_CASES:
        road = er.make_road(case)
        z, dz = road(t)
        dz_num = np.gradient(z, t)
        scale = max(np.abs(dz).max(), 1e-12)
        assert np.abs(dz - dz_num)[5:-5].max() < 2e-3 * scale + 1e-12, case
        zs, dzs = road.scalar(1.2345)
        zz, dd = road(np.array([1.2345]))
        assert zs == pytest.approx(float(zz[0]), abs=1e-12) and dzs == pytest.approx(float(dd[0]), abs=1e-10)
        assert abs(float(road(np.array([0.0]))[0][0])) < 1e-15, case   # every road starts at 0
    iso = er.make_road("iso_C")
    z, _ = iso(np.arange(0, 12.0 + 1e-9, 1e-3))
    assert np.sqrt(np.mean(z ** 2)) == pytest.approx(0.0152, abs=2e-4)
    assert iso.n.min() >= 0.011 and iso.n.max() <= 2.83
    step = er.make_road("step")
    assert float(step(np.array([0.55]))[0][0]) == pytest.approx(0.05)


# ===========================================================================
# FMU vs Exudyn
# ===========================================================================

@lru_cache(maxsize=None)
def _static_values(overrides_items):
    p = er.Params.from_mechanism(**dict(overrides_items))
    s = er.static_equilibrium(p)
    return {"a1": 0.0, "tyre_force": (p.m1 + p.m2 + p.m3 + p.m4) * p.g, "z1": s.z1,
            "z_wheel": s.z_wheel, "spring_force": s.spring_force, "damper_force": 0.0,
            "spring_length": s.spring_length}


@lru_cache(maxsize=None)
def _exudyn_reference(case, initial):
    road, t_end, ov = CASES[case]
    return er.simulate(road, t_end, er.REFERENCE_STEP, params=dict(ov), initial=initial)


def _require_fmu():
    if not FMU_PATH.is_file():
        pytest.fail(f"FMU not found: {FMU_PATH}. Build it first: "
                    f"cd {ROOT} && cargo run --release -- pack  "
                    f"(or set DOUBLE_WISHBONE_FMU=/path/to/DoubleWishbone.fmu)", pytrace=False)


def _write_rows(case, rows):
    import pandas as pd

    RESULTS.mkdir(parents=True, exist_ok=True)
    df_new = pd.DataFrame(rows)
    if CSV_PATH.exists():
        try:
            old = pd.read_csv(CSV_PATH)
            old = old[old["case"] != case]
            df_new = pd.concat([old, df_new], ignore_index=True)
        except Exception:
            pass
    df_new.to_csv(CSV_PATH, index=False)


def _plot(case, t, fmu, ref):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    RESULTS.mkdir(parents=True, exist_ok=True)
    keys = ("z1", "z_wheel", "a1", "spring_force", "tyre_force", "constraint_violation")
    fig, axs = plt.subplots(len(keys), 2, figsize=(12, 2.2 * len(keys)), sharex=True)
    for i, k in enumerate(keys):
        axs[i, 0].plot(t, ref[k], "k-", lw=1.2, label="Exudyn")
        axs[i, 0].plot(t, fmu[k], "r--", lw=1.0, label="FMU")
        axs[i, 0].set_ylabel(k)
        axs[i, 1].plot(t, np.asarray(fmu[k]) - np.asarray(ref[k]), "b-", lw=0.8)
        axs[i, 1].set_ylabel(f"FMU - Exudyn")
        axs[i, 0].grid(True)
        axs[i, 1].grid(True)
    axs[0, 0].legend(loc="best")
    axs[-1, 0].set_xlabel("t [s]")
    axs[-1, 1].set_xlabel("t [s]")
    fig.suptitle(f"DoubleWishbone FMU vs Exudyn reference: {case}")
    fig.tight_layout()
    fig.savefig(RESULTS / f"double_wishbone_vs_exudyn_{case}.png", dpi=90)
    plt.close(fig)


def compare(case, fmu_res, initial=None):
    """Compare an fmpy result with the Exudyn reference; returns (rows, ref).

    ``initial`` None: detect the FMU's start behaviour from z1(0): design
    position (the spec's initial condition) or static equilibrium of the given
    parameters. These differ only for changed parameters."""
    road, t_end, ov = CASES[case]
    static = _static_values(tuple(sorted(ov.items())))
    z10 = float(fmu_res["z1"][0])
    if initial is None:
        if abs(z10 - 0.6) < 1e-7:
            initial = "design"
        elif abs(z10 - static["z1"]) < 1e-6:
            initial = "static"
        else:
            pytest.fail(f"{case}: FMU z1(0) = {z10!r} is neither the design position 0.6 nor "
                        f"the static equilibrium {static['z1']!r}")
    ref = _exudyn_reference(case, initial)
    t = np.asarray(fmu_res["time"], float)
    if t.size != ref["time"].size or np.abs(t - ref["time"]).max() > 1e-9:
        pytest.fail(f"{case}: FMU time grid ({t.size} samples, {t[0]}..{t[-1]}) differs from "
                    f"the 1 ms reference grid ({ref['time'].size} samples)")
    rows = []
    for k in COMPARED:
        f = np.asarray(fmu_res[k], float)
        e = er.relative_rms_error(f, ref[k], static=static[k])
        rows.append({"case": case, "signal": k, "initial": initial,
                     "rel_rms_error": e, "rms_error": er.rms(f - ref[k]),
                     "rms_dynamic_ref": er.rms(ref[k] - static[k]), "static_value": static[k],
                     "max_abs_error": float(np.abs(f - ref[k]).max()),
                     "limit": TOL_MAIN if k in ("a1", "tyre_force") else TOL_OTHER})
    cv = np.abs(np.asarray(fmu_res["constraint_violation"], float)).max()
    rows.append({"case": case, "signal": "constraint_violation", "initial": initial,
                 "rel_rms_error": np.nan, "rms_error": np.nan, "rms_dynamic_ref": np.nan,
                 "static_value": 0.0, "max_abs_error": cv, "limit": TOL_CONSTRAINT})
    return rows, ref


def _print_table(case, rows):
    print(f"\n{case}: FMU vs Exudyn (RMS error / RMS of the dynamic part; initial={rows[0]['initial']})")
    print(f"  {'signal':22s} {'rel. RMS err':>12s} {'limit':>8s} {'RMS err':>12s} {'max |err|':>12s}")
    for r in rows:
        rel = "" if np.isnan(r["rel_rms_error"]) else f"{100 * r['rel_rms_error']:.4f} %"
        lim = f"{r['limit']:.0e}" if r["signal"] == "constraint_violation" else f"{100 * r['limit']:.2g} %"
        rmse = "" if np.isnan(r["rms_error"]) else f"{r['rms_error']:.4e}"
        print(f"  {r['signal']:22s} {rel:>12s} {lim:>8s} {rmse:>12s} {r['max_abs_error']:12.4e}")


HOLD_HINT = ("(hint: an FMU that holds z_road/dz_road constant over the 1 ms communication step "
             "misses by 2-3 %; one that uses z_road + dz_road*(t - t_k) inside the step is "
             "within 0.35 % except on iso_C (2 % on tyre_force), see python/exudyn_reference/README.md)")


@pytest.mark.parametrize("case", list(CASES))
def test_fmu_matches_exudyn(case):
    _require_fmu()
    road, t_end, ov = CASES[case]
    h = COMMUNICATION_STEP.get(case, 1e-3)
    res, wall = run_fmu(road, t_end, overrides=ov, fmu_path=FMU_PATH, output_interval=h, input_dt=h)
    res = res[::int(round(1e-3 / h))]
    rows, ref = compare(case, res)
    _print_table(case, rows)
    print(f"  FMU wall time (simulate_fmu) {wall:.3f} s, Exudyn {ref['wall_time']:.3f} s")
    _write_rows(case, rows)
    _plot(case, ref["time"], res, ref)
    bad = [r for r in rows if not (r["max_abs_error"] < r["limit"]
                                   if r["signal"] == "constraint_violation"
                                   else r["rel_rms_error"] < r["limit"])]
    assert not bad, (f"{case}: " + "; ".join(
        f"{r['signal']} " + (f"max {r['max_abs_error']:.3e} >= {r['limit']:.0e}"
                             if r["signal"] == "constraint_violation"
                             else f"{100 * r['rel_rms_error']:.3f} % >= {100 * r['limit']:.2g} %")
        for r in bad) + " " + HOLD_HINT)
