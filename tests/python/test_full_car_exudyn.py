"""Checks of the Exudyn full car (python/exudyn_reference/full_car.py) against independent figures.

* static equilibrium: the design load of the car (1850 kg, 55 % on the front axle) and the
  statement that the design position is the static equilibrium on a flat road;
* natural frequencies: the hand models of ``full_car_hand_model.py`` and the linkage model of
  ``full_car_linkage.py`` (numpy only; derivation in docs/full_car_hand_model.md, figures stored
  in tests/data/full_car_hand_model.json);
* dynamics: a small road input against the linkage model's linear equations, mirror symmetry,
  step convergence, tyre lift-off.

Run:  <venv>/bin/python -m pytest tests/python/test_full_car_exudyn.py -v -s
"""
from __future__ import annotations

import json
import re
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import exudyn as exu  # noqa: E402

import full_car_hand_model as hm  # noqa: E402
import full_car_linkage as fl  # noqa: E402
from exudyn_reference import full_car as fc  # noqa: E402
from exudyn_reference.runner import relative_rms_error  # noqa: E402

# The car's design load, from its specification: 1850 kg, 55 % of it on the front axle, g = 9.81.
DESIGN_MASS = 1850.0
FRONT_AXLE_SHARE = 0.55
WEIGHT = 18148.5                                       # N = 1850 x 9.81
TYRE_LOAD = {"FL": 4990.8375, "FR": 4990.8375,         # N = 18148.5 x 0.55 / 2
             "RL": 4083.4125, "RR": 4083.4125}         # N = 18148.5 x 0.45 / 2
#: the specification's motion ratio dL/dz_W of the coil-over (5 digits)
MOTION_RATIO = 0.64743
#: The specification states that the design position is the static equilibrium to 1e-11 m
#: (another model, with exact free lengths). The file's free lengths are rounded to 1e-9 m, which
#: moves the equilibrium by ~1.5e-9 rad of lower-arm angle (the hand model's residual forces);
#: Exudyn's static solve moves the design position by 2.7e-9 (largest coordinate).
DESIGN_POSITION_TOLERANCE = 1e-8


def _flat(t):
    return t, np.zeros_like(t), np.zeros_like(t)


def _sine(t, amplitude, frequency, delay=0.0):
    w = 2 * np.pi * frequency
    on = t >= delay
    return (t, np.where(on, amplitude * np.sin(w * (t - delay)), 0.0),
            np.where(on, amplitude * w * np.cos(w * (t - delay)), 0.0))


@lru_cache(maxsize=None)
def _car():
    return fl.load_car()


@lru_cache(maxsize=None)
def _exudyn_modes():
    return fc.modes()


# ==========================================================================================
# static equilibrium
# ==========================================================================================

def test_static_solve_stays_at_the_design_position_with_the_design_loads():
    st = fc.static_state()
    print(f"\nstatic solve from the design position: max |q - q_design| {st.max_displacement:.2e}; "
          f"tyre loads " + ", ".join(f"{c} {f:.6f} N" for c, f in st.tyre_force.items())
          + "; coil springs " + ", ".join(f"{c} {f:.4f} N" for c, f in st.spring_compression.items()))
    assert st.max_displacement < DESIGN_POSITION_TOLERANCE
    for c, f in TYRE_LOAD.items():
        assert st.tyre_force[c] == pytest.approx(f, abs=1e-4), c
    total = sum(st.tyre_force.values())
    assert total == pytest.approx(WEIGHT, abs=1e-4)
    assert total == pytest.approx(DESIGN_MASS * 9.81, rel=1e-12)
    front = st.tyre_force["FL"] + st.tyre_force["FR"]
    assert front / total == pytest.approx(FRONT_AXLE_SHARE, abs=1e-9)


def test_hand_model_design_position_is_in_equilibrium():
    """The hand model's generalised forces -dV/dq at the design position vanish: the coil-spring
    preloads, tyre radii and CoG given in the file balance the weight (independent of Exudyn)."""
    r = fl.static_residual(_car())
    print(f"\nhand model -dV/dq at design: {np.array2string(r, precision=2)} (N, N m)")
    assert np.abs(r).max() < 1e-4
    # the tyres carry the weight: sum of Kt (R0 - z_W) over the corners
    loads = {c: t["vertical_stiffness"] * (t["free_radius"] - _car().points[f"{c}.W"][2])
             for c, t in _car().tyre.items()}
    for c, f in TYRE_LOAD.items():
        assert loads[c] == pytest.approx(f, rel=1e-12), c


def test_motion_ratio_geometrically():
    """MR by hand (front-view instant centre of the knuckle) equals the specification's 0.64743
    and dL/dz_W of the 3D closed-loop kinematics (tie rod included)."""
    car = _car()
    model = fl.LinkageModel(car)
    jac = model.measure_jacobians()
    for i, c in enumerate(fl.CORNERS):
        mr = hm.instant_centre_motion_ratio(car, c)
        mr_3d = -jac[f"L.{c}"][6 + i] / jac[f"Wz.{c}"][6 + i]
        print(f"\n{c}: MR instant centre {mr:.10f}, 3D kinematics {mr_3d:.10f}", end="")
        assert mr == pytest.approx(MOTION_RATIO, abs=5e-6)
        assert mr_3d == pytest.approx(mr, rel=1e-7)


# ==========================================================================================
# natural frequencies
# ==========================================================================================

def test_natural_frequencies_match_the_hand_models():
    """Exudyn's complete constrained linearisation (with the joints' geometric stiffness) gives
    the corrected hand model's frequencies within 2 % (heave, pitch, roll, longitudinal, wheel hop
    and tramp), and the ten frequencies of the independent minimal-coordinate linearisation
    within 1e-5, mode by mode. Exudyn's plain ComputeODE2Eigenvalues, which leaves the geometric
    stiffness out, misses the heave frequency by more than 0.3 %. The textbook model's errors
    (3-18 %) are printed, and explained by the next test and docs/full_car_hand_model.md."""
    ex = {}
    for m in _exudyn_modes():
        assert m.label not in ex, f"two Exudyn modes labelled {m.label}"
        ex[m.label] = m.frequency
    link = fl.linkage_modes(_car())
    corrected = hm.corrected_model(_car())["frequencies"]
    text = hm.textbook_model(_car())["frequencies"]

    def rel(label, model):
        return f"{model[label]:9.4f} {ex[label] / model[label] - 1:+7.2%}" if label in model else " " * 17

    print("\nmode          Exudyn [Hz]  linkage (rel. diff)     corrected          textbook")
    for label, f in ex.items():
        print(f"{label:13s} {f:10.6f}  {link[label]:10.6f} {f / link[label] - 1:+.0e}  "
              f"{rel(label, corrected)}  {rel(label, text)}")
    assert set(ex) == set(link) == set(fl.MODE_LABELS)
    for label, f in ex.items():
        assert f == pytest.approx(link[label], rel=1e-5), label
    assert set(corrected) == set(fl.MODE_LABELS) - {"lateral", "yaw"}
    for label, f in corrected.items():
        assert ex[label] == pytest.approx(f, rel=0.02), label

    model = fc.build_full_car(sensors=False)
    fc.solve_static(model)
    ev, _ = model.mbs.ComputeODE2Eigenvalues(fc.solver_settings(1.0, 1.0, 1.0, static=True),
                                             useAbsoluteValues=False,
                                             ignoreAlgebraicEquations=False)
    plain = np.sort(np.sqrt(np.abs(np.real(ev)))) / (2 * np.pi)
    print(f"plain ComputeODE2Eigenvalues [Hz]: {np.array2string(plain, precision=4)}")
    assert abs(plain[0] / link["heave"] - 1) > 3e-3


def test_textbook_model_agrees_once_the_linkage_effects_are_removed():
    """The textbook model (knuckle as the unsprung mass) matches the linkage model without the
    preload terms, the tyres' horizontal springs and the arm masses within 2 % for every mode:
    these three effects are what separates the textbook figures from the real linkage (the
    table of docs/full_car_hand_model.md)."""
    text = hm.textbook_model(_car(), unsprung_parts=("knuckle",))["frequencies"]
    bare = fl.linkage_modes(_car(), first_order_only=True, horizontal=0.0, arm_mass=0.0)
    assert set(text) == set(bare)
    for label, f in text.items():
        print(f"\n{label:12s} textbook {f:8.4f} Hz, bare linkage {bare[label]:8.4f} Hz "
              f"({f / bare[label] - 1:+.2%})", end="")
        assert f == pytest.approx(bare[label], rel=0.02), label


def test_stored_hand_model_figures_are_current():
    """tests/data/full_car_hand_model.json (read by the Rust tests) holds what the hand models
    compute from mechanisms/full_car.json (rewrite: python tests/python/full_car_hand_model.py
    --write)."""
    stored = json.loads(hm.DATA.read_text())
    fresh = json.loads(json.dumps(hm.figures(_car())))
    assert set(stored) == set(fresh)

    def close(a, b, path):
        if isinstance(a, dict):
            assert set(a) == set(b), path
            for k in a:
                close(a[k], b[k], f"{path}.{k}")
        elif isinstance(a, list):
            assert len(a) == len(b), path
            for i, (x, y) in enumerate(zip(a, b)):
                close(x, y, f"{path}[{i}]")
        elif isinstance(a, str):
            assert a == b, path
        else:
            assert a == pytest.approx(b, rel=1e-8), path

    close(stored, fresh, "")


def test_mechanism_reader_names_the_bad_entry():
    """The Exudyn model's reading of the file rejects what it cannot build, naming the entry."""
    from exudyn_reference.mechanism import MechanismError, parse_mechanism

    raw = json.loads((ROOT / "mechanisms" / "full_car.json").read_text())
    cases = [(("forces", 0, "body2"), "FL.uper_arm", 'forces[0].body2: unknown body'),
             (("joints", 4, "point1"), "FL.T_inn", "joints[4].point1: unknown point"),
             (("forces", 2, "road"), {"type": "input", "name": "FL.z"}, "forces[2].road.name"),
             (("forces", 1, "model"), "map", 'forces[1].model: the Exudyn reference models only'),
             (("bodies", 0, "inertia"), [600.0, -1.0, 3100.0], "bodies[0].inertia[1]")]
    for (section, i, key), value, message in cases:
        bad = json.loads(json.dumps(raw))
        bad[section][i][key] = value
        with pytest.raises(MechanismError, match=re.escape(message)):
            parse_mechanism(bad)
    bad = json.loads(json.dumps(raw))
    bad["forces"][3]["stifness"] = 1.0
    with pytest.raises(MechanismError, match=re.escape("forces[3].stifness: unknown key")):
        parse_mechanism(bad)


# ==========================================================================================
# force elements
# ==========================================================================================

def test_anti_roll_bar_follows_its_law():
    """In a displaced configuration, the forces of front_arb's Exudyn connectors on the four
    points equal the law: -k/2 (s_L - s_R) on the left wheel centre, +k/2 (s_L - s_R) on the
    right, the opposite on the chassis points C_L, C_R (s = z_W - z_C)."""
    model = fc.build_full_car(sensors=False)
    mbs, b = model.mbs, model.built
    cur = exu.ConfigurationType.Current
    q = np.array(mbs.systemData.GetODE2Coordinates(cur))
    idx = {n: mbs.GetNodeODE2Index(b.nodes[n]) for n in ("chassis", "FL.knuckle", "FR.knuckle")}
    q[idx["chassis"] + 2] += 0.004          # heave
    q[idx["chassis"] + 3] += 0.02           # roll
    q[idx["chassis"] + 4] -= 0.01           # pitch
    q[idx["FL.knuckle"] + 2] += 0.012
    q[idx["FR.knuckle"] + 2] -= 0.003
    q[idx["FR.knuckle"] + 3] += 0.01
    mbs.systemData.SetODE2Coordinates(list(q), cur)
    ot = exu.OutputVariableType
    arb = model.mech.force("front_arb")
    k = arb["rate"]
    points = {}
    for side in ("left", "right"):
        body, p = arb[f"{side}_body"], arb[f"{side}_point"]
        w = mbs.GetObjectOutputBody(b.bodies[body], ot.Position, b.local(body, p), cur)
        ch = mbs.GetObjectOutputBody(b.bodies["chassis"], ot.Position, b.local("chassis", p), cur)
        points[side] = (np.asarray(w), np.asarray(ch))
    diff = (points["left"][0][2] - points["left"][1][2]) - (points["right"][0][2] - points["right"][1][2])
    expected = {"W_left": -0.5 * k * diff, "W_right": 0.5 * k * diff,
                "C_left": 0.5 * k * diff, "C_right": -0.5 * k * diff}
    got = {key: np.zeros(3) for key in expected}
    for conn in b.forces["front_arb"]:
        f = np.asarray(mbs.GetObjectOutput(conn, ot.Force, cur))
        for marker, sign in zip(mbs.GetObject(conn)["markerNumbers"], (1.0, -1.0)):
            mk = mbs.GetMarker(marker)
            body = mbs.GetObject(mk["bodyNumber"])["name"]
            pos = mbs.GetObjectOutputBody(mk["bodyNumber"], ot.Position, mk["localPosition"], cur)
            side = "left" if pos[1] > 0 else "right"
            got[("C_" if body == "chassis" else "W_") + side] += sign * f
    print(f"\ns_L - s_R = {diff:.6f} m; forces " + ", ".join(f"{k_} {v[2]:.4f} N" for k_, v in got.items()))
    assert abs(diff) > 0.01
    for key, fz in expected.items():
        assert got[key][:2] == pytest.approx([0.0, 0.0], abs=1e-12), key
        assert got[key][2] == pytest.approx(fz, rel=1e-12), key


# ==========================================================================================
# dynamics
# ==========================================================================================

def test_small_road_input_matches_the_linear_linkage_model():
    """1 mm road on the left front wheel (1.5 Hz plus 12 Hz): every signal equals the linkage
    model's linear equations (dampers, tyres and anti-roll bars included) within 0.3 % RMS of
    its dynamic part (the rest is the linkage's nonlinearity: it halves with the amplitude)."""
    t = np.arange(0.0, 1.0 + 1e-12, 1e-3)

    def road(tt):
        w1, w2 = 2 * np.pi * 1.5, 2 * np.pi * 12.0
        return (1e-3 * (np.sin(w1 * tt) + 0.3 * np.sin(w2 * tt)),
                1e-3 * (w1 * np.cos(w1 * tt) + 0.3 * w2 * np.cos(w2 * tt)))

    lin = fl.LinearCar(_car()).simulate({"FL": road}, t)
    roads = {c: _flat(t) for c in fc.CORNERS}
    roads["FL"] = (t, *road(t))
    ex = fc.simulate_full_car(roads, t)
    errors = {k: relative_rms_error(ex[k], lin[k], static=TYRE_LOAD[k[-2:]] if k.startswith("F_")
                                    else 0.0) for k in fc.SIGNALS}
    worst = max(errors, key=errors.get)
    print(f"\nExudyn vs linear linkage model, 1 mm: worst {worst} {100 * errors[worst]:.3f} %; "
          f"a_body_FL {100 * errors['a_body_FL']:.3f} %, F_tyre_FL {100 * errors['F_tyre_FL']:.3f} %; "
          f"Exudyn SolveDynamic {ex['wall_time']:.2f} s")
    assert errors[worst] < 3e-3


def test_identical_left_and_right_roads_give_no_roll():
    """The same 1 cm, 2 Hz sine under both front wheels and, 0.2 s later, under both rear
    wheels: the car is mirror-symmetric, so roll and its rates stay at round-off and every left
    signal equals its right twin, while pitch and heave respond. Round-off here: 1e-10 of the
    pitch signal for angles and rates; 1e-6 for accelerations, which generalised-alpha forms from
    position increments divided by beta h^2 (h = 0.25 ms), amplifying round-off ~1e8-fold."""
    t = np.arange(0.0, 0.6 + 1e-12, 1e-3)
    front, rear = _sine(t, 0.01, 2.0), _sine(t, 0.01, 2.0, delay=0.2)
    r = fc.simulate_full_car({"FL": front, "FR": front, "RL": rear, "RR": rear}, t)
    assert np.all(np.isfinite(np.concatenate([r[k] for k in fc.SIGNALS])))
    assert np.abs(r["pitch"]).max() > 1e-3 and np.abs(r["heave"]).max() > 3e-3
    ratios = {d: np.abs(r[f"roll{d}"]).max() / np.abs(r[f"pitch{d}"]).max()
              for d in ("", "_dot", "_ddot")}
    print("\nsymmetric roads: max |roll| / max |pitch| " + ", ".join(
        f"{'angle' if not d else d[1:]} {v:.1e}" for d, v in ratios.items())
        + f"; max |pitch| {np.abs(r['pitch']).max():.2e} rad, max |heave| "
        f"{np.abs(r['heave']).max():.2e} m")
    assert ratios[""] < 1e-10 and ratios["_dot"] < 1e-10 and ratios["_ddot"] < 1e-6
    for left, right in (("FL", "FR"), ("RL", "RR")):
        for s in fc.CORNER_SIGNALS:
            a, b = r[f"{s}_{left}"], r[f"{s}_{right}"]
            tol = 1e-6 if s == "a_body" else 1e-9
            assert np.abs(a - b).max() <= tol * np.abs(a).max(), f"{s} {left}/{right}"


def test_one_wheel_sine_is_converged_at_the_validation_step():
    """1 cm, 2 Hz sine under the left front wheel only: the run stays finite and physical (tyres
    pressed, the excited corner moving most, roll excited), and halving the validation step
    changes no signal by more than 2e-5 of its dynamic RMS."""
    t = np.arange(0.0, 0.5 + 1e-12, 1e-3)
    roads = {c: _flat(t) for c in fc.CORNERS}
    roads["FL"] = _sine(t, 0.01, 2.0)
    a = fc.simulate_full_car(roads, t)
    b = fc.simulate_full_car(roads, t, h=fc.VALIDATION_STEP / 2)
    assert np.all(np.isfinite(np.concatenate([a[k] for k in fc.SIGNALS])))
    assert all(a[f"F_tyre_{c}"].min() > 3000.0 for c in fc.CORNERS)
    travel = {c: np.abs(a[f"rattle_{c}"]).max() for c in fc.CORNERS}
    assert max(travel, key=travel.get) == "FL"
    assert np.abs(a["roll"]).max() > 1e-3
    errors = {k: relative_rms_error(a[k], b[k], static=TYRE_LOAD[k[-2:]] if k.startswith("F_")
                                    else 0.0) for k in fc.SIGNALS}
    worst = max(errors, key=errors.get)
    print(f"\nh = {fc.VALIDATION_STEP:g} s vs h/2: largest change {worst} {errors[worst]:.1e}; "
          f"SolveDynamic {a['wall_time']:.2f} s and {b['wall_time']:.2f} s for 0.5 s")
    assert errors[worst] < 2e-5


def test_tyre_lifts_off_and_never_pulls():
    """A 3 cm, 10 Hz sine under the left front wheel lifts it off: its tyre force is exactly 0
    while airborne and never negative; the other tyres stay pressed."""
    t = np.arange(0.0, 0.5 + 1e-12, 1e-3)
    roads = {c: _flat(t) for c in fc.CORNERS}
    roads["FL"] = _sine(t, 0.03, 10.0)
    r = fc.simulate_full_car(roads, t)
    f = r["F_tyre_FL"]
    print(f"\nlift-off: F_tyre_FL min {f.min():.1f} N, {np.mean(f == 0.0):.0%} of the samples at 0, "
          f"max {f.max():.0f} N")
    assert f.min() == 0.0 and np.mean(f == 0.0) > 0.05
    assert all(r[f"F_tyre_{c}"].min() > 0.0 for c in ("FR", "RL", "RR"))
