"""Hand models of the full car's natural frequencies (numpy only: independent of Exudyn and Rust).

Derivation and figures: ``docs/full_car_hand_model.md``. The inputs are read straight from the
project's ``mechanisms/full_car.json`` with the json module; the results are stored in
``tests/data/full_car_hand_model.json`` for the Exudyn and Rust linearisations to be compared with.

Three models, all from the data alone:

* ``textbook_model``: the ride-and-handling textbook model. Per corner the wheel rate
  k_w = k_s MR^2 (MR = dL/dz_W of the coil-over, from the front-view instant centre of the
  knuckle), in series with the tyre for the body modes; the anti-roll bar adds its rate to the
  wheel rate in opposite-phase travel; heave and pitch of the sprung mass about its CoG as a
  coupled 2x2 problem, roll about the CoG; wheel hop of the unsprung mass (knuckle + both arms)
  on k_w + k_t, and tramp on k_w + k_arb + k_t.
* ``corrected_model``: the textbook model plus the three effects of the real linkage it leaves
  out, each as a hand formula with kinematic coefficients of one corner (``corner_coefficients``):
  preload terms in the wheel rate, effective unsprung mass, the tyres' horizontal springs.
* the linkage model (``full_car_linkage.py``): the exact undamped linearisation in ten minimal
  coordinates; its variants switch the three effects off one by one.
"""
from __future__ import annotations

import json

import numpy as np

from full_car_linkage import (AXLES, CORNERS, PARTS, ROOT, Car, Corner, skew_vector, linkage_modes,
                              load_car)


def _line_intersection(p1, p2, p3, p4):
    """Intersection of the lines p1-p2 and p3-p4 in the (y, z) plane."""
    d1, d2 = p2 - p1, p4 - p3
    t = np.linalg.solve(np.column_stack([d1, -d2]), p3 - p1)
    return p1 + t[0] * d1


def instant_centre_motion_ratio(car: Car, corner: str) -> float:
    """MR = dL/dz_W at design, by hand: front-view instant centres (all pivots in one plane).

    The lower arm turns about a with rate w_l; d moves with w_l x (d - a). The knuckle turns
    about its instant centre I (the intersection of the lines a-d and c-b) with rate w_k, and
    d's velocity is also w_k x (d - I): w_k = w_l |d - a| / |d - I| (same sense here, as I lies
    beyond a on the line d-a). Then dz_W = w_k (y_W - y_I) and
    dL = -u . v_S4 with v_S4 = w_l x (S4 - a), u the unit vector from S4 to S1."""
    p = {k: car.points[f"{corner}.{k}"][1:] for k in ("a", "b", "c", "d", "W", "S1", "S4")}
    ic = _line_intersection(p["a"], p["d"], p["c"], p["b"])

    def v(omega, r):   # planar velocity of point r turning about the origin with rate omega
        return omega * np.array([-r[1], r[0]])

    w_l = 1.0
    v_d = v(w_l, p["d"] - p["a"])
    w_k = v_d[0] / v(1.0, p["d"] - ic)[0]
    dz_w = v(w_k, p["W"] - ic)[1]
    u = (p["S1"] - p["S4"]) / np.linalg.norm(p["S1"] - p["S4"])
    dl = -u @ v(w_l, p["S4"] - p["a"])
    return float(abs(dl / dz_w))

# --------------------------------------------------------------------------------------------
# textbook model
# --------------------------------------------------------------------------------------------

def textbook_model(car: Car | None = None, unsprung_parts=PARTS) -> dict:
    """Frequencies [Hz] and the intermediate figures of the textbook model (the unsprung mass of
    a corner: the masses of ``unsprung_parts``)."""
    car = car or load_car()
    ms, inertia, cog = car.bodies["chassis"]
    out = {"motion_ratio": {}, "wheel_rate": {}, "ride_rate": {}, "roll_ride_rate": {}}
    for c in CORNERS:
        mr = instant_centre_motion_ratio(car, c)
        kw = car.spring[c][0] * mr ** 2
        kt = car.tyre[c]["vertical_stiffness"]
        ka = car.arb["front" if c[0] == "F" else "rear"]
        out["motion_ratio"][c] = mr
        out["wheel_rate"][c] = kw
        out["ride_rate"][c] = kw * kt / (kw + kt)
        out["roll_ride_rate"][c] = (kw + ka) * kt / (kw + ka + kt)
    # heave and pitch about the sprung CoG: z_i = z - x_i theta with x_i the corner's x - x_CoG
    x = {c: car.points[f"{c}.W"][0] - cog[0] for c in CORNERS}
    y = {c: car.points[f"{c}.W"][1] - cog[1] for c in CORNERS}
    kr = out["ride_rate"]
    k_hp = np.array([[sum(kr[c] for c in CORNERS), -sum(kr[c] * x[c] for c in CORNERS)],
                     [-sum(kr[c] * x[c] for c in CORNERS), sum(kr[c] * x[c] ** 2 for c in CORNERS)]])
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([ms, inertia[1]]), k_hp))
    w2 = np.sort(np.real(w2))
    f = {"heave": np.sqrt(w2[0]) / (2 * np.pi), "pitch": np.sqrt(w2[1]) / (2 * np.pi)}
    k_roll = sum(out["roll_ride_rate"][c] * y[c] ** 2 for c in CORNERS)
    f["roll"] = np.sqrt(k_roll / inertia[0]) / (2 * np.pi)
    for axle, (left, _) in AXLES.items():
        mu = sum(car.bodies[f"{left}.{p}"][0] for p in unsprung_parts)
        kw, kt, ka = out["wheel_rate"][left], car.tyre[left]["vertical_stiffness"], car.arb[axle]
        f[f"{axle}_hop"] = np.sqrt((kw + kt) / mu) / (2 * np.pi)
        f[f"{axle}_tramp"] = np.sqrt((kw + ka + kt) / mu) / (2 * np.pi)
        out[f"unsprung_mass_{axle}"] = mu
    out["frequencies"] = {k: float(v) for k, v in f.items()}
    out["heave_pitch_stiffness"] = k_hp.tolist()
    out["roll_stiffness"] = float(k_roll)
    return out


def corner_coefficients(car: Car, corner: str, h: float = 1e-4) -> dict:
    """Kinematic coefficients of one corner against the wheel-centre travel z_W (chassis held),
    from the corner's closed-loop kinematics by central differences in the lower-arm angle:
    MR = -dL/dz_W, d2L/dz_W^2, track change dy_W/dz_W, the effective unsprung mass
    sum_i m_i |dr_i/dz_W|^2 + w_i^T I_i w_i (w_i: body rotation rate per unit travel) and the
    gravity term g sum_i m_i d2z_i/dz_W^2."""
    kin = Corner(car, corner)
    w0 = car.points[f"{corner}.W"]

    def state(delta):
        r_l, f_l = kin.pose("lower_arm", delta)
        w = kin.pose("knuckle", delta)[1](w0)
        length = np.linalg.norm(f_l(car.points[f"{corner}.S4"]) - car.points[f"{corner}.S1"])
        parts = {p: kin.pose(p, delta) for p in PARTS}
        return w, length, parts

    (wp, lp, pp), (w_0, l0, p0), (wm, lm, pm) = state(h), state(0.0), state(-h)
    z1, z2 = (wp[2] - wm[2]) / (2 * h), (wp[2] - 2 * w_0[2] + wm[2]) / h ** 2
    l1, l2 = (lp - lm) / (2 * h), (lp - 2 * l0 + lm) / h ** 2

    def second(f1, f2):            # d2f/dz_W^2 from derivatives in delta
        return (f2 * z1 - f1 * z2) / z1 ** 3

    mass, gravity = 0.0, 0.0
    for part in PARTS:
        m, inertia, cog = car.bodies[f"{corner}.{part}"]
        v = (pp[part][1](cog) - pm[part][1](cog)) / (2 * h) / z1
        w = skew_vector((pp[part][0] - pm[part][0]) / (2 * h)) / z1
        mass += m * v @ v + inertia @ (w * w)
        zc = [pp[part][1](cog)[2], p0[part][1](cog)[2], pm[part][1](cog)[2]]
        gravity += m * car.g * second((zc[0] - zc[2]) / (2 * h), (zc[0] - 2 * zc[1] + zc[2]) / h ** 2)
    return {"motion_ratio": -l1 / z1, "d2L_dz2": second(l1, l2),
            "track_change": (wp[1] - wm[1]) / (2 * h) / z1, "unsprung_mass": mass,
            "gravity_rate": gravity}


def corrected_model(car: Car | None = None) -> dict:
    """The textbook model with the three effects of the linkage it leaves out, each by a hand
    formula (docs/full_car_hand_model.md):

    1. preload terms: wheel rate k_w* = k MR^2 + F d2L/dz_W^2 + g sum m_i d2z_i/dz_W^2 (F the
       coil-over tension at rest, negative in compression);
    2. effective unsprung mass m_u* of ``corner_coefficients`` instead of the summed masses;
    3. the tyres' horizontal springs Kh at the wheel centres, h = z_CoG - z_W below the CoG:
       longitudinal x, heave z and pitch theta coupled (W moves by x - h theta), and lateral y
       with roll phi (W moves by y + h_r phi, h_r = h + |y_W| |dy_W/dz_W| adding the track change
       of the rolling suspension); masses: the whole car in x and y, the sprung mass in z."""
    car = car or load_car()
    ms, inertia, cog = car.bodies["chassis"]
    m_total = sum(b[0] for b in car.bodies.values())
    co = {c: corner_coefficients(car, c) for c in CORNERS}
    kz = np.zeros((3, 3))       # (x, z, theta)
    ky = np.zeros((2, 2))       # (y, phi)
    f = {}
    for c in CORNERS:
        k, free = car.spring[c]
        t = car.tyre[c]
        kt, kh = t["vertical_stiffness"], t["horizontal_stiffness"]
        ka = car.arb["front" if c[0] == "F" else "rear"]
        w = car.points[f"{c}.W"]
        tension = k * (np.linalg.norm(car.points[f"{c}.S4"] - car.points[f"{c}.S1"]) - free)
        kw = k * co[c]["motion_ratio"] ** 2 + tension * co[c]["d2L_dz2"] + co[c]["gravity_rate"]
        co[c]["wheel_rate"] = kw
        x, y, h = w[0] - cog[0], w[1] - cog[1], cog[2] - w[2]
        j = np.array([0.0, 1.0, -x])
        kz += kw * kt / (kw + kt) * np.outer(j, j) + kh * np.outer([1.0, 0.0, -h], [1.0, 0.0, -h])
        hr = h + abs(y) * abs(co[c]["track_change"])
        ky += (np.outer([1.0, hr], [1.0, hr]) * kh
               + np.diag([0.0, (kw + ka) * kt / (kw + ka + kt) * y ** 2]))
        axle = "front" if c[0] == "F" else "rear"
        f[f"{axle}_hop"] = np.sqrt((kw + kt) / co[c]["unsprung_mass"]) / (2 * np.pi)
        f[f"{axle}_tramp"] = np.sqrt((kw + ka + kt) / co[c]["unsprung_mass"]) / (2 * np.pi)
    wz = np.sort(np.real(np.linalg.eigvals(np.linalg.solve(np.diag([m_total, ms, inertia[1]]), kz))))
    wy = np.sort(np.real(np.linalg.eigvals(np.linalg.solve(np.diag([m_total, inertia[0]]), ky))))
    # x-z-theta: heave, pitch, then the longitudinal mode; y-phi: roll, then a lateral mode that
    # is not reported (the real one mixes with yaw, which this estimate leaves out: 7 % off)
    f["heave"], f["pitch"], f["longitudinal"] = np.sqrt(wz) / (2 * np.pi)
    f["roll"] = np.sqrt(wy[0]) / (2 * np.pi)
    return {"frequencies": {k: float(v) for k, v in f.items()}, "corners": co}

# --------------------------------------------------------------------------------------------
# stored figures
# --------------------------------------------------------------------------------------------

DATA = ROOT / "tests" / "data" / "full_car_hand_model.json"
#: linkage-model variants that switch the effects the textbook model leaves out off one by one
VARIANTS = {
    "linkage": {},
    "linkage_without_preload_terms": {"first_order_only": True},
    "linkage_without_preload_terms_and_horizontal_springs": {"first_order_only": True,
                                                             "horizontal": 0.0},
    "linkage_without_preload_terms_horizontal_springs_and_arm_masses": {
        "first_order_only": True, "horizontal": 0.0, "arm_mass": 0.0},
}


def figures(car: Car | None = None) -> dict:
    """Everything stored in tests/data/full_car_hand_model.json."""
    car = car or load_car()
    tb = textbook_model(car)
    corrected = corrected_model(car)
    corrected["corners"] = {c: corrected["corners"][c] for c in ("FL", "RL")}
    out = {
        "description": "Natural frequencies [Hz] of the full car (mechanisms/full_car.json) "
                       "linearised at its static equilibrium, from the hand models of "
                       "tests/python/full_car_hand_model.py (derivation: "
                       "docs/full_car_hand_model.md). 'textbook': per-corner wheel rates in "
                       "series with the tyres, sprung mass about its CoG. 'linkage': the exact "
                       "undamped linearisation in ten minimal coordinates; an engine's "
                       "linearisation (Exudyn: 3e-8) should match it to 1e-5. The other "
                       "'linkage_without_...' entries switch effects off one by one; "
                       "'corrected': the textbook model with the three effects as hand formulas "
                       "(corner coefficients of FL and RL; FR and RR are their mirror images).",
        "textbook": {k: tb[k] for k in ("frequencies", "motion_ratio", "wheel_rate", "ride_rate",
                                        "roll_ride_rate", "roll_stiffness",
                                        "heave_pitch_stiffness", "unsprung_mass_front",
                                        "unsprung_mass_rear")},
        "textbook_knuckle_as_unsprung_mass": textbook_model(car, ("knuckle",))["frequencies"],
        "corrected": corrected,
    }
    for name, kw in VARIANTS.items():
        out[name] = linkage_modes(car, **kw)
    return out


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description="Print the hand models' figures, or --write them "
                                             f"to {DATA.relative_to(ROOT)}.")
    ap.add_argument("--write", action="store_true")
    args = ap.parse_args(argv)
    text = json.dumps(figures(), indent=1) + "\n"
    if args.write:
        DATA.parent.mkdir(parents=True, exist_ok=True)
        DATA.write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
