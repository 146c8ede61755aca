"""Hand calculation of the double A-arm quarter car's static joint loads at its design position.

Independent of Exudyn and of the Rust engine: the statics of the linkage in its plane (every
hard point has x = 0 and every pivot axis is x), from the hard points and masses of
``mechanisms/double_a_arm.json``. At the design position, the nominal design's static
equilibrium, the tyre carries the whole weight (J1 leaves the chassis free along z). Unknowns:
the force R3 of J3 on the knuckle (at b), the force R4 of J4 on the lower arm (at d) and the
spring tension T along S1 -> S4. Equations: the upper arm's moment about c, the knuckle's forces
and its moment about d, the lower arm's moment about a. Then the force balances of the upper arm,
the lower arm and the chassis give J2's, J5's and J1's reactions on their second bodies (the
upper arm, the chassis, the chassis); J1's z component must come out 0 and T must be the file's
spring preload Ks (L_design - L0), which is what makes the design the equilibrium.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

MECHANISM = Path(__file__).resolve().parents[2] / "mechanisms" / "double_a_arm.json"


def _moment(r, f):
    """x component of r x f for vectors in the y-z plane, given as (y, z)."""
    return r[0] * f[1] - r[1] * f[0]


def static_joint_loads(path: Path = MECHANISM) -> dict:
    """reaction_J<k>_<x|y|z> (force on the joint's second body, global axes) and the spring
    tension ``T`` (tension positive), at the design position."""
    m = json.loads(path.read_text())
    pt = {k: np.array(v[1:], float) for k, v in m["points"].items()}    # (y, z)
    body = {b["name"]: b for b in m["bodies"]}
    g = -m["gravity"][2]
    mass = {n: body[n]["mass"] for n in body}
    cog = {n: np.array(body[n]["position"][1:], float) for n in body}
    weight = {n: np.array([0.0, -mass[n] * g]) for n in body}
    tyre = np.array([0.0, g * sum(mass.values())])
    u = (pt["S4"] - pt["S1"]) / np.linalg.norm(pt["S4"] - pt["S1"])
    up, kn, lo = "upper_arm", "knuckle_wheel", "lower_arm"
    # unknowns x = (R3y, R3z, R4y, R4z, T); each row: coefficients, right-hand side
    A, rhs = np.zeros((5, 5)), np.zeros(5)
    # upper arm, moment about c: (b - c) x (-R3) + (cog - c) x W2 = 0
    rb = pt["b"] - pt["c"]
    A[0, :2] = [rb[1], -rb[0]]
    rhs[0] = -_moment(cog[up] - pt["c"], weight[up])
    # knuckle forces: R3 - R4 + tyre + W3 = 0
    A[1, [0, 2]] = [1.0, -1.0]
    A[2, [1, 3]] = [1.0, -1.0]
    rhs[1:3] = -(tyre + weight[kn])
    # knuckle moment about d: (b - d) x R3 + (W - d) x tyre + (cog - d) x W3 = 0
    rb = pt["b"] - pt["d"]
    A[3, :2] = [-rb[1], rb[0]]
    rhs[3] = -_moment(pt["W"] - pt["d"], tyre) - _moment(cog[kn] - pt["d"], weight[kn])
    # lower arm moment about a: (d - a) x R4 + (S4 - a) x (-T u) + (cog - a) x W4 = 0
    rd = pt["d"] - pt["a"]
    A[4, 2:4] = [-rd[1], rd[0]]
    A[4, 4] = -_moment(pt["S4"] - pt["a"], u)
    rhs[4] = -_moment(cog[lo] - pt["a"], weight[lo])
    R3y, R3z, R4y, R4z, T = np.linalg.solve(A, rhs)
    R3, R4 = np.array([R3y, R3z]), np.array([R4y, R4z])
    R2 = R3 - weight[up]                       # upper arm: R2 - R3 + W2 = 0
    R5 = R4 - T * u + weight[lo]               # lower arm: R4 - R5 - T u + W4 = 0
    R1 = R2 - R5 - T * u - weight["chassis_quarter"]   # chassis: R1 - R2 + R5 + T u + W1 = 0
    out = {"T": float(T)}
    for k, r in enumerate((R1, R2, R3, R4, R5), start=1):
        out.update({f"reaction_J{k}_x": 0.0, f"reaction_J{k}_y": float(r[0]),
                    f"reaction_J{k}_z": float(r[1])})
    return out
