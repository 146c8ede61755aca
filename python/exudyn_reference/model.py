"""Exudyn model of the double A-arm quarter car, built from ``mechanisms/double_a_arm.json``.

Independent reference for the project's ``DoubleWishbone`` FMU: the model is the project's
mechanism file (``double_a_arm.json``, or ``double_a_arm_cylindrical.json`` for the joint at a of
the paper "Optimization Process for Ride Quality of a Nonlinear Suspension Model Based on
Newton-Euler's Augmented Formulation"), read by ``mechanism.py`` and built by ``build.py``;
nothing is shared with the Rust implementation.

Bodies (``ObjectRigidBody`` on ``NodeRigidBodyRxyz``, reference point = CoG, principal inertia
axes = global axes at design), numbered in the file's order as in the paper:

    1 chassis_quarter, 2 upper_arm, 3 knuckle_wheel, 4 lower_arm

Joints (the file's order, axes global at the design position):

    J1 ground-1 prismatic along z          constrainedAxes [1,1,0, 1,1,1]
    J2 1-2 revolute about x at c           [1,1,1, 0,1,1]
    J3 2-3 spherical at b
    J4 3-4 spherical at d
    J5 4-1 at a:  'revolute'  (default)    [1,1,1, 0,1,1]
                  'cylindrical' (paper)    [0,1,1, 0,1,1]  (statically unstable out of plane)

Forces:
    gravity (the file's vector) on all bodies
    coil-over S1 (body 1) - S4 (body 4): F_tension = Ks (L - L0) + Ns dL/dt, the file's one
        spring_damper element, plus its linear cvsa_damper on the same points when the file
        has one (then Ns is that element's linear_damping and the spring's damping is 0)
    tyre (vertical_contact): from the ground point A = (x_W, y_W, 0) to W on body 3, a Python
        user function carrying the road z_A(t), dz_A(t):
            Fz_on_wheel = Kt (R0 - (z_W - z_A)) + Nt (dz_A - dz_W)     (bilateral)
        x, y force components are zero (vertical tyre only).
        With ``tyre_liftoff=True``: Fz = max(0, Fz).

``Params`` overrides the file's masses, spring, tyre and gravity (the FMU's parameters).
"""
from __future__ import annotations

from dataclasses import dataclass, field, asdict

import numpy as np

import exudyn as exu

from .build import build
from .mechanism import load_mechanism

#: joint at a -> the project's mechanism file with that joint
MECHANISM_FILES = {
    "revolute": "double_a_arm.json",
    "cylindrical": "double_a_arm_cylindrical.json",
}
#: paper body number -> body name in the mechanism file
BODY_NAMES = {1: "chassis_quarter", 2: "upper_arm", 3: "knuckle_wheel", 4: "lower_arm"}
JOINT_KEYS = ("J1", "J2", "J3", "J4", "J5")
#: the spherical joints (Exudyn ObjectJointSpherical); the others are ObjectJointGeneric
SPHERICAL_JOINTS = ("J3", "J4")


def coil_over(mech):
    """(the spring_damper element, the linear cvsa_damper element or None) of the quarter car."""
    springs = [f for f in mech.forces if f["type"] == "spring_damper"]
    dampers = [f for f in mech.forces if f["type"] == "cvsa_damper"]
    if len(springs) != 1 or len(dampers) > 1:
        raise ValueError("the quarter car needs one spring_damper and at most one cvsa_damper")
    return springs[0], (dampers[0] if dampers else None)


def tyre_element(mech):
    (tyre,) = [f for f in mech.forces if f["type"] == "vertical_contact"]
    return tyre


@dataclass
class Params:
    """Overridable model parameters (``from_mechanism``: the values of double_a_arm.json)."""
    m1: float
    m2: float
    m3: float
    m4: float
    Ks: float
    Ns: float
    Kt: float
    Nt: float
    L0: float
    R0: float
    g: float

    @classmethod
    def from_mechanism(cls, **overrides) -> "Params":
        m = load_mechanism(MECHANISM_FILES["revolute"])
        (s, d), t = coil_over(m), tyre_element(m)
        p = cls(**{f"m{i}": m.body(n).mass for i, n in BODY_NAMES.items()},
                Ks=s["stiffness"], Ns=s["damping"] + (d["linear_damping"] if d else 0.0),
                L0=s["free_length"],
                Kt=t["stiffness"], Nt=t["damping"], R0=t["free_radius"], g=-m.gravity[2])
        for k, v in overrides.items():
            if not hasattr(p, k):
                raise KeyError(f"unknown parameter {k!r}")
            setattr(p, k, float(v))
        return p

    def to_dict(self):
        return asdict(self)

    def apply(self, mech):
        """Copy of the mechanism with these parameters."""
        m = mech.copy()
        for i, n in BODY_NAMES.items():
            m.body(n).mass = getattr(self, f"m{i}")
        spring, damper = coil_over(m)
        spring.update(stiffness=self.Ks, free_length=self.L0,
                      damping=0.0 if damper else self.Ns)
        if damper:
            damper["linear_damping"] = self.Ns
        tyre_element(m).update(stiffness=self.Kt, damping=self.Nt, free_radius=self.R0)
        m.gravity = np.array([0.0, 0.0, -self.g])
        return m


@dataclass
class QuarterCarModel:
    """Handles to the assembled Exudyn system and its items."""
    SC: object
    mbs: object
    params: Params
    joint_a: str
    tyre_liftoff: bool
    road: object
    hp: dict                      # hardpoints (numpy arrays, global, design)
    com: dict                     # body CoGs
    bodies: dict                  # 'ground', 1..4 -> ObjectIndex
    nodes: dict                   # 1..4 -> NodeIndex
    joints: dict                  # J1..J5 -> ObjectIndex
    joint_free: dict              # J1..J5 -> list of free local axes (0..5)
    joint_first: dict             # J1..J5 -> paper number of the joint's first body (0 ground)
    spring: object                # the coil spring connector (with the damping if no damper)
    damper: object                # the linear damper connector on S1-S4, or None
    tyre: object
    road_fn: list = field(default_factory=list)
    sensors: dict = field(default_factory=dict)


def build_model(params: Params | None = None, road=None, joint_a: str = "revolute",
                tyre_liftoff: bool = False, add_sensors: bool = True,
                sensor_period: float = 1e-3, mechanism: str | None = None,
                reactions: bool = False) -> QuarterCarModel:
    """Create and assemble the Exudyn quarter car.

    ``road``: callable object with ``scalar(t) -> (z_A, dz_A)`` (see road.py);
    None = flat road. ``mechanism``: None, the file of ``joint_a`` (``MECHANISM_FILES``); or a
    mechanism file whose joint at a (J5) is given ``joint_a``'s type, as the DoubleWishbone FMU's
    ``joint_a`` switches ``double_a_arm.json`` (which keeps its separate damper element).
    ``reactions``: sensors for the joint reactions, the bodies' accelerations and the rotations
    the reactions need (``runner.collect`` then returns them).
    """
    from .road import StaticRoad

    if joint_a not in MECHANISM_FILES:
        raise ValueError(f"joint_a must be one of {list(MECHANISM_FILES)}")
    p = params if params is not None else Params.from_mechanism()
    road = road if road is not None else StaticRoad()
    mech = p.apply(load_mechanism(mechanism or MECHANISM_FILES[joint_a]))
    mech.joints[JOINT_KEYS.index("J5")]["type"] = joint_a
    spring, damper = coil_over(mech)
    tyre = tyre_element(mech)
    tyre["unilateral"] = bool(tyre_liftoff)
    built = build(mech, roads={tyre["name"]: road.scalar})
    mbs = built.mbs

    hp = dict(mech.points)
    hp["A"] = np.array([hp["W"][0], hp["W"][1], 0.0])
    com = {i: mech.body(n).position for i, n in BODY_NAMES.items()}
    bodies = {"ground": built.ground, **{i: built.bodies[n] for i, n in BODY_NAMES.items()}}
    nodes = {i: built.nodes[n] for i, n in BODY_NAMES.items()}
    names = [j["name"] for j in mech.joints]
    joints = {k: built.joints[n] for k, n in zip(JOINT_KEYS, names)}
    free = {k: built.joint_free[n] for k, n in zip(JOINT_KEYS, names)}
    number = {n: i for i, n in BODY_NAMES.items()} | {"ground": 0}
    first = {k: number[j["body1"]] for k, j in zip(JOINT_KEYS, mech.joints)}
    model = QuarterCarModel(SC=built.sc, mbs=mbs, params=p, joint_a=joint_a,
                            tyre_liftoff=tyre_liftoff, road=road, hp=hp, com=com, bodies=bodies,
                            nodes=nodes, joints=joints, joint_free=free, joint_first=first,
                            spring=built.forces[spring["name"]],
                            damper=built.forces[damper["name"]] if damper else None,
                            tyre=built.forces[tyre["name"]], road_fn=built.road_fn[tyre["name"]])

    if add_sensors:
        S = model.sensors
        ot = exu.OutputVariableType

        from exudyn.itemInterface import SensorNode, SensorBody, SensorObject
        kw = dict(storeInternal=True, writeToFile=False)
        S["p1"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[1], outputVariableType=ot.Position, **kw))
        S["v1"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[1], outputVariableType=ot.Velocity, **kw))
        S["a1"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[1], outputVariableType=ot.Acceleration, **kw))
        S["pW"] = mbs.AddSensor(SensorBody(bodyNumber=bodies[3], localPosition=hp["W"] - com[3],
                                           outputVariableType=ot.Position, **kw))
        S["vW"] = mbs.AddSensor(SensorBody(bodyNumber=bodies[3], localPosition=hp["W"] - com[3],
                                           outputVariableType=ot.Velocity, **kw))
        S["L"] = mbs.AddSensor(SensorObject(objectNumber=model.spring, outputVariableType=ot.Distance, **kw))
        # Exudyn's spring-damper Force output is the 3D vector f_SD * (p1-p0)/L
        S["Fs"] = mbs.AddSensor(SensorObject(objectNumber=model.spring, outputVariableType=ot.Force, **kw))
        S["dS"] = mbs.AddSensor(SensorObject(objectNumber=model.spring, outputVariableType=ot.Displacement, **kw))
        if model.damper is not None:
            S["Fd"] = mbs.AddSensor(SensorObject(objectNumber=model.damper, outputVariableType=ot.Force, **kw))
        for name, oj in joints.items():
            otd = ot.Displacement if name in SPHERICAL_JOINTS else ot.DisplacementLocal
            S[f"{name}_disp"] = mbs.AddSensor(SensorObject(objectNumber=oj,
                                                           outputVariableType=otd, **kw))
            if name in ("J1", "J2", "J5"):
                S[f"{name}_rot"] = mbs.AddSensor(SensorObject(objectNumber=oj,
                                                              outputVariableType=ot.Rotation, **kw))
        if reactions:
            # reaction forces (runner.joint_reactions): spherical joints give them in global
            # axes, generic joints in the frame of their first marker, turning with that body
            for name, oj in joints.items():
                otf = ot.Force if name in SPHERICAL_JOINTS else ot.ForceLocal
                S[f"{name}_F"] = mbs.AddSensor(SensorObject(objectNumber=oj,
                                                            outputVariableType=otf, **kw))
            for i in (1, 2, 3, 4):
                S[f"acc{i}"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[i],
                                                        outputVariableType=ot.Acceleration, **kw))
            for i in sorted({b for b in first.values() if b}):
                S[f"R{i}"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[i],
                                                      outputVariableType=ot.RotationMatrix, **kw))
        # out-of-plane motion monitors (neutral modes, should stay exactly 0)
        S["p3"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[3], outputVariableType=ot.Position, **kw))
        S["rot3"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[3], outputVariableType=ot.Rotation, **kw))
        S["p4"] = mbs.AddSensor(SensorNode(nodeNumber=nodes[4], outputVariableType=ot.Position, **kw))

    mbs.Assemble()
    return model
