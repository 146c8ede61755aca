"""DoubleWishbone FMU vs the independent Exudyn reference (python/exudyn_reference).

Two groups of tests:

* ``test_exudyn_*``: checks of the Exudyn model (built from ``mechanisms/double_a_arm.json``) on
  its own against the analytic figures below (static balance, the planar linearisation), the
  known behaviour of the paper's cylindrical joint, Newton's law for its joint reactions and the
  hand calculation of the static joint loads (``quarter_car_statics.py``).
  They need no FMU.
* ``test_fmu_matches_exudyn``: runs ``fmu/DoubleWishbone.fmu`` through ``fmpy.simulate_fmu``
  (inputs z_road, dz_road as a structured array, 1 ms output and communication interval) and the
  Exudyn model on the same road, from Exudyn's own static equilibrium, and compares a1,
  tyre_force, z1, v1, z_wheel, spring_length, travel, spring_force, damper_force, the fifteen
  joint reaction components, constraint_violation and velocity_violation. It FAILS (does not
  skip) when the FMU file is missing: build it with ``cargo run --release -- pack``.

The cases, the error measure and the tolerances with their justification are in
``double_wishbone_cases.py``; parameter variations and the static start are in
``test_double_wishbone_variants.py``.

Outputs: results/double_wishbone_vs_exudyn_<case>.png (plots) and
results/double_wishbone_vs_exudyn.csv (one row per case and signal).

Run:  <venv>/bin/python -m pytest tests/python/test_double_wishbone_exudyn.py -v -s
      (-k exudyn for the FMU-free checks only)
"""
from __future__ import annotations

import numpy as np
import pytest

import double_wishbone_cases as dc
from double_wishbone_cases import er, case
from quarter_car_statics import static_joint_loads

# FMU comparison on the road cases: name -> case (road, duration [s], FMU start values)
ROAD_CASES = {
    "step": case("step", 3.0),
    "sine_1Hz": case("sine_1Hz", 3.0),
    "sine_10Hz": case("sine_10Hz", 2.0),
    "iso_C": case("iso_C", 8.0),
    "step_m1_500_Ks_60000": case("step", 3.0, m1=500.0, Ks=60000.0),
}
# Communication step: 1 ms. The ISO class C road at 20 m/s has content up to 56 Hz: an FMU that
# followed z_road + dz_road (t - t_k) inside a 1 ms step would lose ~2 % of the tyre force to the
# input hold alone; DoubleWishbone adds the road's curvature estimated from the last three
# dz_road samples and stays within 0.3 % at 1 ms.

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
    """Halving the reference step changes every compared output by < 0.05 % RMS of its dynamic
    part, the joint reactions by < 0.1 % (reaction_J1_y, the small difference of the chassis's
    lateral loads, moves by up to 0.052 %; the others by at most 0.03 %): ten times below
    their tolerances."""
    h = er.REFERENCE_STEP
    a = er.simulate(case, t_end, h, reactions=True)
    b = er.simulate(case, t_end, h / 2, reactions=True)
    errs = {k: er.relative_rms_error(a[k], b[k]) for k in dc.TOLERANCE}
    worst = max(errs, key=errs.get)
    print(f"\n{case}: h={h:g} vs h/2: " + ", ".join(f"{k} {100 * v:.4f} %" for k, v in errs.items())
          + f"; largest {worst}")
    assert all(v < (1e-3 if k in er.REACTION_OUTPUTS else 5e-4) for k, v in errs.items())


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


def test_exudyn_reactions_balance_every_body():
    """The reactions as mapped from Exudyn's joint outputs (``runner.joint_reactions``: frame
    and sign) satisfy Newton's law on each of the four bodies at every sample of the step run:
    m_i a_i = m_i g + (reactions of the joints whose second body it is) - (those whose first
    body it is) + coil-over and tyre forces. A joint force taken with the wrong sign or, for J5,
    in the lower arm's turning frame leaves residuals of hundreds to thousands of newtons."""
    r = dc.exudyn_run(ROAD_CASES["step"])
    p = er.Params.from_mechanism()
    g = np.array([0.0, 0.0, -p.g])
    R = {j: np.stack([r[f"reaction_{j}_{a}"] for a in "xyz"], axis=1) for j in er.model.JOINT_KEYS}
    coil = (r["spring_force"] + r["damper_force"])[:, None] * r["spring_direction"]  # on S1
    tyre = np.zeros_like(coil)
    tyre[:, 2] = r["tyre_force"]
    residual = {
        "chassis": p.m1 * (r["acc1"] - g) - R["J1"] + R["J2"] - R["J5"] - coil,
        "upper_arm": p.m2 * (r["acc2"] - g) - R["J2"] + R["J3"],
        "knuckle_wheel": p.m3 * (r["acc3"] - g) - R["J3"] + R["J4"] - tyre,
        "lower_arm": p.m4 * (r["acc4"] - g) - R["J4"] + R["J5"] + coil,
    }
    worst = {b: float(np.abs(v).max()) for b, v in residual.items()}
    print(f"\nmax |Newton residual| per body [N]: {worst}; largest reaction "
          f"{max(float(np.abs(v).max()) for v in R.values()):.1f} N")
    assert max(worst.values()) < 1e-6


def test_exudyn_static_reactions_match_the_hand_calculation():
    """Exudyn's static joint loads at the design position against the planar statics of the
    linkage (``quarter_car_statics``, from the file's hard points and masses alone)."""
    hand, s = static_joint_loads(), er.static_equilibrium()
    d = max(abs(hand[k] - s.reactions[k]) for k in er.REACTION_OUTPUTS)
    print(f"\nstatic joint loads: max |Exudyn - hand| {d:.2e} N; J4 {hand['reaction_J4_y']:.4f}, "
          f"{hand['reaction_J4_z']:.4f} N; spring tension {hand['T']:.6f} N")
    assert d < 1e-6
    assert hand["T"] == pytest.approx(-SPRING_PRELOAD, rel=1e-9)
    assert abs(hand["reaction_J1_z"]) < 1e-9          # J1 is free along z: the tyre carries all


def test_exudyn_static_reactions_equal_the_dynamic_start():
    """The static solver reports its multipliers with the opposite sign of the dynamic solver
    (``runner.REACTION_SIGN``); mapped, its reactions equal those of the dynamic run at t = 0,
    which starts from that static equilibrium (and whose mapping the balance test checks)."""
    for c in (ROAD_CASES["step"], ROAD_CASES["step_m1_500_Ks_60000"]):
        r, s = dc.exudyn_run(c), dc.static_values(c)
        d = max(abs(float(r[k][0]) - s[k]) for k in er.REACTION_OUTPUTS)
        big = max(abs(s[k]) for k in er.REACTION_OUTPUTS)
        print(f"\n{c}: max |static - dynamic(0)| {d:.2e} N of {big:.1f} N")
        assert d < 1e-6 and big > 4000.0


# ===========================================================================
# FMU vs Exudyn on the road cases
# ===========================================================================

HOLD_HINT = ("(hint: an FMU that holds z_road/dz_road constant over the 1 ms communication step "
             "misses by 2-3 %; one that uses z_road + dz_road*(t - t_k) inside the step is "
             "within 0.35 % except on iso_C (2 % on tyre_force), see python/exudyn_reference/README.md)")


@pytest.mark.parametrize("name", list(ROAD_CASES))
def test_fmu_matches_exudyn(name):
    rows, _, _ = dc.run_and_compare(name, ROAD_CASES[name])
    assert all(r["passed"] for r in rows), f"{name}: {dc.failures(rows)} {HOLD_HINT}"
