"""DoubleWishbone FMU vs the Exudyn reference with changed parameters, and its static start.

* ``test_fmu_variant_matches_exudyn``: the FMU with one parameter off its nominal value (m2, m3,
  m4, Kt, Nt, Ns, Ls0 within their declared ranges), with the paper's cylindrical joint at a
  (``joint_a`` = 1) and with the unilateral tyre (``tyre_liftoff``, on the 10 Hz sine where the
  wheel leaves the road), each against the Exudyn model built from the same start values
  (``double_wishbone_cases``: signals, error measure, tolerances).
* ``test_variant_changes_the_reference``: each change moves the Exudyn reference by at least
  ten times the tolerance of some compared signal, so an FMU that ignored the parameter would
  fail the comparison; the cylindrical joint at a is the exception the physics dictates (planar
  runs are identical, ``test_exudyn_revolute_and_cylindrical_planar_runs_identical``).
* ``test_fmu_starts_in_static_equilibrium``: the FMU's outputs at t = 0 (positions, forces,
  reactions) against Exudyn's static solver for the nominal and three changed designs, and for
  the nominal design against the hand calculation of the joint loads (``quarter_car_statics``).

Cost: 7.5 s of CPU, 14 to 16 s of wall time on the shared 2-core machine under a load of 7.
"""
from __future__ import annotations

import numpy as np
import pytest

import double_wishbone_cases as dc
from double_wishbone_cases import case, er, run_fmu
from quarter_car_statics import static_joint_loads

VARIANTS = {
    "m2_8": case("step", 1.5, m2=8.0),
    "m3_50": case("step", 1.5, m3=50.0),
    "m4_12": case("step", 1.5, m4=12.0),
    "Kt_180000": case("step", 1.5, Kt=180000.0),
    "Nt_2000": case("sine_10Hz", 1.0, Nt=2000.0),
    "Ns_2500": case("step", 1.5, Ns=2500.0),
    "Ls0_0.56": case("step", 1.5, Ls0=0.56),
    "joint_a_cylindrical": case("step", 1.5, joint_a=1),
    "tyre_liftoff": case("sine_10Hz", 1.0, tyre_liftoff=True),
}
#: an FMU that ignored the change would miss by at least this many times some tolerance
SENSITIVITY = 10.0


@pytest.mark.parametrize("name", list(VARIANTS))
def test_fmu_variant_matches_exudyn(name):
    rows, res, ref = dc.run_and_compare(name, VARIANTS[name], plot_it=False)
    if name == "tyre_liftoff":
        lifted = float(np.mean(ref["tyre_force"] == 0.0))
        print(f"  wheel off the road for {100 * lifted:.1f} % of the samples (Exudyn)")
        assert lifted > 0.05
        assert np.all(np.asarray(res["tyre_force"]) >= 0.0)
    assert all(r["passed"] for r in rows), f"{name}: {dc.failures(rows)}"


@pytest.mark.parametrize("name", list(VARIANTS))
def test_variant_changes_the_reference(name):
    c = VARIANTS[name]
    ref, nominal, static = dc.exudyn_run(c), dc.exudyn_run(c.nominal()), dc.static_values(c)
    ratio = {k: er.relative_rms_error(nominal[k], ref[k], static=static[k]) / limit
             for k, limit in dc.TOLERANCE.items()}
    worst = max(ratio, key=ratio.get)
    print(f"\n{name}: the nominal reference misses the changed one by {ratio[worst]:.3g} x the "
          f"tolerance of {worst}")
    if name == "joint_a_cylindrical":
        assert max(ratio.values()) < 1e-3
    else:
        assert ratio[worst] > SENSITIVITY


# ---------------------------------------------------------------------------
# The static-equilibrium start
# ---------------------------------------------------------------------------

STATIC_DESIGNS = {
    "nominal": {},
    "m1_500_Ks_60000": {"m1": 500.0, "Ks": 60000.0},
    "Ls0_0.56": {"Ls0": 0.56},
    "m3_50_Kt_180000_cylindrical": {"m3": 50.0, "Kt": 180000.0, "joint_a": 1},
}
# Both static solutions are converged far below these limits (Exudyn's Newton to 1e-12, the
# engine's to a tenth of its 1e-10 projection tolerance; measured: positions within 1.4e-13 m,
# forces within 6e-9 N); a changed design moves the positions by millimetres or more.
STATIC_POSITIONS = ("z1", "z_wheel", "spring_length", "travel")
STATIC_FORCES = ("spring_force", "tyre_force") + tuple(dc.REACTION_OUTPUTS)
LIMIT_POSITION = 1e-9    # m
LIMIT_FORCE = 1e-6       # N
LIMIT_REST = {"v1": 1e-12, "a1": 1e-8, "damper_force": 1e-9}


@pytest.mark.parametrize("name", list(STATIC_DESIGNS))
def test_fmu_starts_in_static_equilibrium(name):
    sv = STATIC_DESIGNS[name]
    dc.require_fmu()
    res, _ = run_fmu("static", 1e-3, fmu_path=dc.FMU_PATH, outputs=dc.OUTPUTS,
                     fmu_start_values=sv)
    s = dc.static_values(case("static", 1e-3, **sv))
    nominal = dc.static_values(case("static", 1e-3))
    err = {k: abs(float(res[k][0]) - s[k]) for k in STATIC_POSITIONS + STATIC_FORCES}
    rest = {k: abs(float(res[k][0])) for k in LIMIT_REST}
    print(f"\n{name}: Exudyn static z1 {s['z1']:.9f} m, z_wheel {s['z_wheel']:.9f} m, spring "
          f"{s['spring_force']:.4f} N; FMU t=0 max |position error| "
          f"{max(err[k] for k in STATIC_POSITIONS):.2e} m, max |force error| "
          f"{max(err[k] for k in STATIC_FORCES):.2e} N, at rest {rest}")
    bad = [k for k in STATIC_POSITIONS if not err[k] < LIMIT_POSITION]
    bad += [k for k in STATIC_FORCES if not err[k] < LIMIT_FORCE]
    bad += [k for k, limit in LIMIT_REST.items() if not rest[k] < limit]
    assert not bad, f"{name}: t = 0 differs from Exudyn's static equilibrium in {bad}"
    if sv:
        assert abs(s["z1"] - nominal["z1"]) > 1e-3 or abs(s["travel"] - nominal["travel"]) > 1e-3
    else:
        # the nominal design rests at its design position: the hand calculation's loads
        hand = static_joint_loads()
        hand["spring_force"] = hand["T"]
        d = {k: abs(float(res[k][0]) - hand[k]) for k in STATIC_FORCES if k in hand}
        print(f"  max |FMU - hand calculation| {max(d.values()):.2e} N")
        assert max(d.values()) < LIMIT_FORCE
