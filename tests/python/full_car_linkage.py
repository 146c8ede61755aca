"""The full car's linkage model: exact linearisation in minimal coordinates (numpy only).

Independent of Exudyn and of the Rust engine: the inputs are read straight from the project's
``mechanisms/full_car.json`` with the json module. Ten coordinates: chassis x, y, z, roll, pitch,
yaw and the four lower-arm angles. Every body's position follows from them (rigid chassis motion
composed with each corner's closed-loop kinematics, solved here by Newton's method); the potential
of gravity, coil springs, tyres (vertical and horizontal) and anti-roll bars, differentiated
twice, gives the stiffness, the bodies' velocities the mass matrix. ``first_order_only`` drops the
preload (second-order kinematic) terms of the stiffness, ``arm_mass`` scales the arm masses,
``horizontal`` scales the tyres' horizontal springs. ``LinearCar`` adds the linear dampers and
integrates the linear equations for small road inputs. Used by ``full_car_hand_model.py``
(derivation: docs/full_car_hand_model.md).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
MECHANISM = ROOT / "mechanisms" / "full_car.json"
CORNERS = ("FL", "FR", "RL", "RR")
AXLES = {"front": ("FL", "FR"), "rear": ("RL", "RR")}
PARTS = ("lower_arm", "upper_arm", "knuckle")
CHASSIS_MOTIONS = ("longitudinal", "lateral", "heave", "roll", "pitch", "yaw")


@dataclass
class Car:
    """The data of full_car.json the hand models need."""
    g: float
    points: dict          # name -> np.array (global, design)
    bodies: dict          # name -> (mass, principal inertia (3,), CoG)
    spring: dict          # corner -> (stiffness, free length)
    damper: dict          # corner -> linear damping along S1-S4
    tyre: dict            # corner -> dict of the tyre element
    arb: dict             # axle -> rate


def load_car(path: Path = MECHANISM) -> Car:
    raw = json.loads(Path(path).read_text())
    pts = {k: np.array(v, float) for k, v in raw["points"].items()}
    bodies = {b["name"]: (float(b["mass"]), np.array(b["inertia"], float),
                          np.array(b["position"], float)) for b in raw["bodies"]}
    forces = {f["name"]: f for f in raw["forces"]}
    spring = {c: (forces[f"{c}.spring"]["stiffness"], forces[f"{c}.spring"]["free_length"])
              for c in CORNERS}
    tyre = {c: forces[f"{c}.tyre"] for c in CORNERS}
    damper = {c: forces[f"{c}.damper"]["linear_damping"] for c in CORNERS}
    arb = {"front": forces["front_arb"]["rate"], "rear": forces["rear_arb"]["rate"]}
    return Car(g=-raw["gravity"][2], points=pts, bodies=bodies, spring=spring, damper=damper,
               tyre=tyre, arb=arb)


# --------------------------------------------------------------------------------------------
# corner kinematics
# --------------------------------------------------------------------------------------------

def _rx(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rotation(w):
    """Rotation matrix of the rotation vector w (Rodrigues)."""
    th = np.linalg.norm(w)
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-300:
        return np.eye(3) + k
    return np.eye(3) + np.sin(th) / th * k + (1 - np.cos(th)) / th ** 2 * (k @ k)


class Corner:
    """Closed-loop kinematics of one corner relative to the chassis, as a function of the lower
    arm angle delta about +x: the upper arm angle beta and the knuckle rotation vector w follow
    from ball joint b (3 equations) and the tie rod length (1 equation)."""

    def __init__(self, car: Car, corner: str):
        self.p = {k: car.points[f"{corner}.{k}"] for k in
                  ("a", "b", "c", "d", "W", "S1", "S4", "T_in", "T_out")}
        self.tie = float(np.linalg.norm(self.p["T_out"] - self.p["T_in"]))
        self._cache = {}

    def solve(self, delta: float):
        """(beta, knuckle rotation R_k, knuckle translation: x -> d(delta) + R_k (x - d0))."""
        if delta in self._cache:
            return self._cache[delta]
        p = self.p
        d = p["a"] + _rx(delta) @ (p["d"] - p["a"])

        def residual(x):
            r = _rotation(x[1:])
            b_arm = p["c"] + _rx(x[0]) @ (p["b"] - p["c"])
            b_knuckle = d + r @ (p["b"] - p["d"])
            t_out = d + r @ (p["T_out"] - p["d"])
            return np.concatenate([b_knuckle - b_arm, [np.linalg.norm(t_out - p["T_in"]) - self.tie]])

        x = np.zeros(4)
        for _ in range(20):
            jac = np.empty((4, 4))
            for i in range(4):
                e = np.zeros(4)
                e[i] = 1e-7
                jac[:, i] = (residual(x + e) - residual(x - e)) / 2e-7
            step = np.linalg.solve(jac, residual(x))
            x = x - step
            if np.abs(step).max() < 1e-16:
                break
        out = (x[0], _rotation(x[1:]), d)
        self._cache[delta] = out
        return out

    def pose(self, part: str, delta: float):
        """(rotation, map design point -> position) of a corner body in chassis design axes."""
        beta, r_k, d = self.solve(delta)
        if part == "lower_arm":
            r, origin, o0 = _rx(delta), self.p["a"], self.p["a"]
        elif part == "upper_arm":
            r, origin, o0 = _rx(beta), self.p["c"], self.p["c"]
        else:
            r, origin, o0 = r_k, d, self.p["d"]
        return r, (lambda x: origin + r @ (np.asarray(x) - o0))

# --------------------------------------------------------------------------------------------
# linkage model: exact linearisation in minimal coordinates
# --------------------------------------------------------------------------------------------

def _rxyz(phi, theta, psi):
    cx, sx, cy, sy, cz, sz = (np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta),
                              np.cos(psi), np.sin(psi))
    return (np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
            @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
            @ np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]))


def skew_vector(w):
    return 0.5 * np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]])


N_COORDINATES = 10


class LinkageModel:
    """q = (x, y, z, roll, pitch, yaw of the chassis CoG; delta_FL, delta_FR, delta_RL, delta_RR).

    ``measures(q)`` gives every length the forces depend on; ``potential`` is written in them:

        V = g sum m_i z_i + sum_c [ k_c/2 (L_c - L0_c)^2 + Kt/2 (R0 - z_W)^2
                                    + Kh/2 ((x_W - x_W0)^2 + (y_W - y_W0)^2) ]
            + sum_axles k_arb/4 (s_L - s_R)^2,      s = z_W - z_C (C: chassis point at W0)
    """

    def __init__(self, car: Car, arm_mass: float = 1.0, horizontal: float = 1.0):
        self.car = car
        self.corners = {c: Corner(car, c) for c in CORNERS}
        self.arm_mass = arm_mass
        self.horizontal = horizontal
        self.r0 = car.bodies["chassis"][2]

    def body_poses(self, q):
        """name -> (rotation, point map design -> global) of every body."""
        rc = _rxyz(*q[3:6])
        r0 = self.r0

        def chassis(x):
            return q[:3] + r0 + rc @ (np.asarray(x) - r0)

        poses = {"chassis": (rc, chassis)}
        for i, c in enumerate(CORNERS):
            for part in PARTS:
                r, local = self.corners[c].pose(part, q[6 + i])
                poses[f"{c}.{part}"] = (rc @ r, (lambda g: (lambda x: chassis(g(x))))(local))
        return poses

    def mass(self, name):
        m, inertia, cog = self.car.bodies[name]
        return (m * self.arm_mass if name.endswith("_arm") else m), inertia, cog

    def measures(self, q) -> dict:
        car, poses = self.car, self.body_poses(q)
        chassis = poses["chassis"][1]
        out = {"gravity": sum(self.mass(n)[0] * car.g * f(self.mass(n)[2])[2]
                              for n, (_, f) in poses.items())}
        for c in CORNERS:
            w0 = car.points[f"{c}.W"]
            w = poses[f"{c}.knuckle"][1](w0)
            out[f"L.{c}"] = float(np.linalg.norm(
                poses[f"{c}.lower_arm"][1](car.points[f"{c}.S4"]) - chassis(car.points[f"{c}.S1"])))
            out[f"Wx.{c}"], out[f"Wy.{c}"], out[f"Wz.{c}"] = w - np.array([w0[0], w0[1], 0.0])
            out[f"s.{c}"] = w[2] - chassis(w0)[2]
            out[f"S1z.{c}"] = chassis(car.points[f"{c}.S1"])[2]
        for axle, (left, right) in AXLES.items():
            out[f"arb.{axle}"] = out[f"s.{left}"] - out[f"s.{right}"]
        return out

    def springs(self):
        """(rate, measure, free value) of every spring; V_springs = sum rate/2 (measure - free)^2."""
        car, out = self.car, []
        for c in CORNERS:
            t = car.tyre[c]
            kh = self.horizontal * t["horizontal_stiffness"]
            out += [(car.spring[c][0], f"L.{c}", car.spring[c][1]),
                    (t["vertical_stiffness"], f"Wz.{c}", t["free_radius"]),
                    (kh, f"Wx.{c}", 0.0), (kh, f"Wy.{c}", 0.0)]
        out += [(0.5 * car.arb[axle], f"arb.{axle}", 0.0) for axle in AXLES]
        return out

    def potential(self, q):
        m = self.measures(q)
        return m["gravity"] + sum(0.5 * k * (m[name] - free) ** 2
                                  for k, name, free in self.springs())

    def _unit(self, i, h):
        e = np.zeros(N_COORDINATES)
        e[i] = h
        return e

    def gradient(self, h=1e-6):
        return np.array([(self.potential(self._unit(i, h)) - self.potential(self._unit(i, -h)))
                         / (2 * h) for i in range(N_COORDINATES)])

    def stiffness(self, h=1e-4):
        """Hessian of V at design (central differences)."""
        n = N_COORDINATES
        k = np.zeros((n, n))
        for i in range(n):
            for j in range(i, n):
                ei, ej = self._unit(i, h), self._unit(j, h)
                k[i, j] = k[j, i] = (self.potential(ei + ej) - self.potential(ei - ej)
                                     - self.potential(ej - ei) + self.potential(-ei - ej)) / (4 * h * h)
        return k

    def measure_jacobians(self, h=1e-6) -> dict:
        """name -> d(measure)/dq at design."""
        plus = [self.measures(self._unit(i, h)) for i in range(N_COORDINATES)]
        minus = [self.measures(self._unit(i, -h)) for i in range(N_COORDINATES)]
        return {k: np.array([(p[k] - m[k]) / (2 * h) for p, m in zip(plus, minus)])
                for k in plus[0]}

    def first_order_stiffness(self):
        """Stiffness without the preload terms: sum rate J^T J over the springs' measures
        (J their first derivatives; gravity and the second derivatives of the measures left out)."""
        jac = self.measure_jacobians()
        return sum(k * np.outer(jac[name], jac[name]) for k, name, _ in self.springs())

    def velocity_jacobians(self, h=1e-6):
        """name -> (J_v of the CoG, J_w of the angular velocity), both 3 x 10, at design."""
        plus = [self.body_poses(self._unit(i, h)) for i in range(N_COORDINATES)]
        minus = [self.body_poses(self._unit(i, -h)) for i in range(N_COORDINATES)]
        jac = {}
        for name in plus[0]:
            cog = self.mass(name)[2]
            jv = np.column_stack([(p[name][1](cog) - m[name][1](cog)) / (2 * h)
                                  for p, m in zip(plus, minus)])
            # dR/dq_i at R = I is the skew matrix of the angular velocity per unit rate of q_i
            jw = np.column_stack([skew_vector((p[name][0] - m[name][0]) / (2 * h))
                                  for p, m in zip(plus, minus)])
            jac[name] = (jv, jw)
        return jac

    def mass_matrix(self, jac):
        m_q = np.zeros((N_COORDINATES, N_COORDINATES))
        for name, (jv, jw) in jac.items():
            m, inertia, _ = self.mass(name)
            m_q += m * jv.T @ jv + jw.T @ np.diag(inertia) @ jw
        return m_q

    def damping_matrix(self, jac_measures):
        """Linear dampers along S1-S4 and the tyres' vertical and horizontal dampers."""
        car = self.car
        c_q = np.zeros((N_COORDINATES, N_COORDINATES))
        for c in CORNERS:
            t = car.tyre[c]
            for rate, name in ((car.damper[c], f"L.{c}"), (t["vertical_damping"], f"Wz.{c}"),
                               (t["horizontal_damping"], f"Wx.{c}"),
                               (t["horizontal_damping"], f"Wy.{c}")):
                c_q += rate * np.outer(jac_measures[name], jac_measures[name])
        return c_q


MODE_LABELS = CHASSIS_MOTIONS + ("front_hop", "front_tramp", "rear_hop", "rear_tramp")


def mode_shares(model: LinkageModel, jac: dict, shape: np.ndarray) -> dict:
    """Kinetic-energy share of each mode label: the six chassis motions, and for the wheel modes
    the share of the axle's corner bodies when its knuckles move vertically in phase (hop) or in
    opposite phase (tramp), 0 for the other kind."""
    energy = {}
    jv, jw = jac["chassis"]
    m, inertia, _ = model.mass("chassis")
    v, w = jv @ shape, jw @ shape
    for k in range(3):
        energy[CHASSIS_MOTIONS[k]] = m * v[k] ** 2
        energy[CHASSIS_MOTIONS[3 + k]] = inertia[k] * w[k] ** 2
    axle_energy, in_phase = {}, {}
    for axle, corners in AXLES.items():
        axle_energy[axle] = 0.0
        for c in corners:
            for part in PARTS:
                jv, jw = jac[f"{c}.{part}"]
                m, inertia, _ = model.mass(f"{c}.{part}")
                v, w = jv @ shape, jw @ shape
                axle_energy[axle] += m * v @ v + inertia @ (w * w)
        z = [(jac[f"{c}.knuckle"][0] @ shape)[2] for c in corners]
        in_phase[axle] = z[0] * z[1] > 0
    total = sum(energy.values()) + sum(axle_energy.values())
    shares = {k: e / total for k, e in energy.items()}
    for axle, e in axle_energy.items():
        shares[f"{axle}_hop"] = e / total if in_phase[axle] else 0.0
        shares[f"{axle}_tramp"] = 0.0 if in_phase[axle] else e / total
    return shares


def linkage_modes(car: Car | None = None, first_order_only: bool = False, arm_mass: float = 1.0,
                  horizontal: float = 1.0) -> dict:
    """{label: frequency [Hz]} of the linkage model. Each mode gets the label of the motion
    holding most of its kinetic energy, one mode per label (an assignment maximising the summed
    shares, which matters only where rig modes mix); free rigid-body modes (no horizontal
    springs) are left out."""
    from scipy.linalg import eigh
    from scipy.optimize import linear_sum_assignment

    model = LinkageModel(car or load_car(), arm_mass=arm_mass, horizontal=horizontal)
    jac = model.velocity_jacobians()
    k_q = model.first_order_stiffness() if first_order_only else model.stiffness()
    w2, shapes = eigh(k_q, model.mass_matrix(jac))
    keep = [k for k in range(w2.size) if w2[k] > 1e-6 * w2.max()]
    score = np.array([[mode_shares(model, jac, shapes[:, k])[label] for label in MODE_LABELS]
                      for k in keep])
    rows, cols = linear_sum_assignment(-score)
    return {MODE_LABELS[c]: float(np.sqrt(w2[keep[r]]) / (2 * np.pi)) for r, c in zip(rows, cols)}


def static_residual(car: Car | None = None):
    """Generalised forces -dV/dq at the design position [N, N m]: zero at the static equilibrium."""
    return -LinkageModel(car or load_car()).gradient()


class LinearCar:
    """The linkage model's linear equations M q'' + C q' + K q = sum_c J_Wz,c^T (Kt z_c + Nt dz_c)
    about the static equilibrium, and the car signals they give (for small road inputs)."""

    def __init__(self, car: Car | None = None):
        self.model = LinkageModel(car or load_car())
        self.jac = self.model.measure_jacobians()
        self.m = self.model.mass_matrix(self.model.velocity_jacobians())
        self.k = self.model.stiffness()
        self.c = self.model.damping_matrix(self.jac)

    def simulate(self, roads: dict, t_out):
        """roads: corner -> callable t -> (z, dz) (missing corners flat); signals on t_out."""
        from scipy.integrate import solve_ivp

        car, jac, n = self.model.car, self.jac, N_COORDINATES
        m_inv = np.linalg.inv(self.m)
        tyres = [(jac[f"Wz.{c}"], car.tyre[c]["vertical_stiffness"],
                  car.tyre[c]["vertical_damping"], roads[c]) for c in CORNERS if c in roads]

        def road_force(t):
            f = np.zeros(n)
            for j, kt, nt, road in tyres:
                z, dz = road(t)
                f += j * (kt * z + nt * dz)
            return f

        def rhs(t, x):
            q, v = x[:n], x[n:]
            return np.concatenate([v, m_inv @ (road_force(t) - self.c @ v - self.k @ q)])

        t_out = np.asarray(t_out, float)
        sol = solve_ivp(rhs, (t_out[0], t_out[-1]), np.zeros(2 * n), method="DOP853",
                        t_eval=t_out, rtol=1e-10, atol=1e-13)
        q, v = sol.y[:n], sol.y[n:]
        a = np.column_stack([rhs(t, x)[n:] for t, x in zip(t_out, sol.y.T)])
        out = {"time": t_out}
        for c in CORNERS:
            t = car.tyre[c]
            z, dz = (np.array([roads[c](tt) for tt in t_out]).T if c in roads
                     else (np.zeros_like(t_out), np.zeros_like(t_out)))
            jw = jac[f"Wz.{c}"]
            static = t["vertical_stiffness"] * (t["free_radius"] - car.points[f"{c}.W"][2])
            out[f"a_body_{c}"] = jac[f"S1z.{c}"] @ a
            out[f"rattle_{c}"] = jac[f"L.{c}"] @ q
            out[f"v_rattle_{c}"] = jac[f"L.{c}"] @ v
            out[f"F_tyre_{c}"] = (static + t["vertical_stiffness"] * (z - jw @ q)
                                  + t["vertical_damping"] * (dz - jw @ v))
        for name, i in (("heave", 2), ("roll", 3), ("pitch", 4)):
            out[name], out[f"{name}_dot"], out[f"{name}_ddot"] = q[i], v[i], a[i]
        return out
