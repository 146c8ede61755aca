"""Build an Exudyn system from a mechanism file read by ``mechanism.py``.

Item by item (all axes global at the design position, where every body's reference point is its
CoM and its reference rotation the file's ``rotation_xyz``):

* body: ``ObjectRigidBody`` on ``NodeRigidBodyRxyz`` (Cardan xyz angles, as the format's
  ``rotation_xyz``), gravity as a body load when the file has ``gravity``;
* spherical: ``ObjectJointSpherical``; revolute, cylindrical, prismatic, fixed:
  ``ObjectJointGeneric`` whose frame has the joint axis as one of its axes (the global axis itself
  when the file's axis is a coordinate axis, else the frame's z axis), with that axis's rotation
  (revolute), translation (prismatic) or both (cylindrical) left free; distance:
  ``ObjectConnectorDistance``;
* spring_damper (linear laws only), cvsa_damper model "linear": ``ObjectConnectorSpringDamper``,
  tension F = stiffness (L - free_length) + damping dL/dt;
* vertical_contact and tyre: ``ObjectConnectorCartesianSpringDamper`` from a ground point under the
  design wheel centre W0 (same x, y, z = 0) to W, with a Python force user function carrying the
  road height z(t), dz(t):
  Fz = Kt (R0 - (z_W - z_road)) + Nt (dz_road - dz_W), max(0, Fz) when unilateral, and for the
  tyre Fx = -Kh (x_W - x_W0) - Nh dx_W, Fy likewise; all on W;
* anti_roll_bar: the bar's potential V = rate/4 (s_L - s_R)^2, s = z_W - z_C the vertical travel
  of each wheel point W against the chassis point C that coincides with it at design, is a
  quadratic form in the vertical displacements of the four points W_L, C_L, W_R, C_R with
  coefficient vector (1, -1, -1, 1). Its matrix rate/2 (1,-1,-1,1)(1,-1,-1,1)^T has zero row sums,
  so it is exactly a set of vertical (global z) springs between pairs of the four points: +rate/2
  on W_L-C_L, W_R-C_R, W_L-W_R, C_L-C_R and -rate/2 on W_L-C_R, C_L-W_R. Six
  ``ObjectConnectorCartesianSpringDamper`` with stiffness (0, 0, +-rate/2) realise the law
  (force on W_L: -rate/2 (s_L - s_R), on W_R: +rate/2 (s_L - s_R), the opposite on C_L, C_R) with
  Exudyn's own analytic Jacobians.

Road signals: an element's road of type ``input`` takes the callable given for that input name
(``t -> (z, dz)``); ``constant`` and ``cosine_step`` are evaluated here. Every road sits in a
one-element list (``Built.road_fn[element name]``) so that a static solve can freeze it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
from exudyn.utilities import RigidBodyInertia

from .mechanism import Mechanism
from .road import StepRoad


@dataclass
class Built:
    """Exudyn handles of a built mechanism, by the file's names."""
    sc: object                                      # the SystemContainer owning mbs
    mbs: object
    mech: Mechanism
    ground: object
    bodies: dict = field(default_factory=dict)      # name -> ObjectIndex ('ground' included)
    nodes: dict = field(default_factory=dict)       # name -> NodeIndex
    joints: dict = field(default_factory=dict)      # name -> ObjectIndex
    joint_free: dict = field(default_factory=dict)  # name -> free local axes (0..5)
    forces: dict = field(default_factory=dict)      # name -> ObjectIndex or list of them
    road_fn: dict = field(default_factory=dict)     # element name -> [callable t -> (z, dz)]

    def local(self, body: str, p) -> np.ndarray:
        """Body-fixed coordinates of the global design point p (zero vector for ground: global)."""
        if body == "ground":
            return np.asarray(p, float)
        return self.mech.body(body).local(p)


def joint_frame(axis) -> tuple[np.ndarray, int]:
    """(rotation of the joint frame, index of the frame axis along ``axis``)."""
    a = np.asarray(axis, float)
    for k in range(3):
        if abs(abs(a[k]) - 1.0) < 1e-15:
            return np.eye(3), k
    helper = np.eye(3)[int(np.argmin(np.abs(a)))]
    x = np.cross(helper, a)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(a, x), a]), 2


def _constrained_axes(kind: str, k: int) -> list:
    c = [1, 1, 1, 1, 1, 1]
    if kind in ("prismatic", "cylindrical"):
        c[k] = 0
    if kind in ("revolute", "cylindrical"):
        c[3 + k] = 0
    return c


def signal_road(signal: dict, inputs: dict):
    """Callable t -> (z, dz) of a road signal."""
    kind = signal["type"]
    if kind == "input":
        name = signal["name"]
        if name not in inputs:
            raise KeyError(f"no road given for input {name!r}")
        return inputs[name]
    if kind == "constant":
        value = float(signal["value"])
        return lambda t: (value, 0.0)
    if kind == "cosine_step":
        return StepRoad(height=signal["height"], t0=signal["start"], rise=signal["duration"]).scalar
    raise ValueError(f"unsupported road signal {kind!r}")


def build(mech: Mechanism, inputs: dict | None = None, roads: dict | None = None,
          gravity=None, show: bool = False) -> Built:
    """Create the Exudyn items of ``mech`` in a new system (not assembled).

    ``inputs``: input name -> callable t -> (z, dz); ``roads``: element name -> callable,
    overriding the element's own road signal; ``gravity``: overrides the file's vector."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.CreateGround(referencePosition=[0.0, 0.0, 0.0])
    built = Built(sc=sc, mbs=mbs, mech=mech, ground=ground)
    built.bodies["ground"] = ground
    g = mech.gravity if gravity is None else np.asarray(gravity, float)
    g = [0.0, 0.0, 0.0] if g is None else list(g)
    for b in mech.bodies:
        inertia = RigidBodyInertia(mass=b.mass, inertiaTensor=b.inertia, com=np.zeros(3))
        o = mbs.CreateRigidBody(name=b.name, referencePosition=b.position,
                                referenceRotationMatrix=b.rotation, inertia=inertia,
                                initialVelocity=list(b.velocity),
                                initialAngularVelocity=list(b.angular_velocity),
                                gravity=g, nodeType=exu.NodeType.RotationRxyz, create2D=False,
                                show=show)
        built.bodies[b.name] = o
        built.nodes[b.name] = mbs.GetObject(o)["nodeNumber"]
    for j in mech.joints:
        _add_joint(built, j, show)
    inputs = inputs or {}
    roads = roads or {}
    for f in mech.forces:
        _add_force(built, f, inputs, roads, show)
    return built


def _add_joint(built: Built, j: dict, show: bool):
    mbs = built.mbs
    items = [built.bodies[j["body1"]], built.bodies[j["body2"]]]
    kind, name = j["type"], j["name"]
    if kind == "spherical":
        built.joints[name] = mbs.CreateSphericalJoint(name=name, itemNumbers=items,
                                                      position=j["point"], show=show)
        built.joint_free[name] = [3, 4, 5]
    elif kind == "distance":
        built.joints[name] = mbs.CreateDistanceConstraint(
            name=name, itemNumbers=items, localPosition0=built.local(j["body1"], j["point1"]),
            localPosition1=built.local(j["body2"], j["point2"]), distance=j["length"], show=show)
        built.joint_free[name] = []
    else:
        rot, k = joint_frame(j.get("axis", [1.0, 0.0, 0.0]))
        axes = _constrained_axes(kind, k)
        built.joints[name] = mbs.CreateGenericJoint(name=name, itemNumbers=items,
                                                    position=j["point"], rotationMatrixAxes=rot,
                                                    constrainedAxes=axes, show=show)
        built.joint_free[name] = [i for i, c in enumerate(axes) if not c]


def _road_holder(built: Built, f: dict, inputs: dict, roads: dict) -> list:
    fn = roads.get(f["name"]) or signal_road(f["road"], inputs)
    holder = [fn]
    built.road_fn[f["name"]] = holder
    return holder


def _add_force(built: Built, f: dict, inputs: dict, roads: dict, show: bool):
    mbs, kind, name = built.mbs, f["type"], f["name"]
    if kind in ("spring_damper", "cvsa_damper"):
        k = f["stiffness"] if kind == "spring_damper" else 0.0
        c = f["damping"] if kind == "spring_damper" else f["linear_damping"]
        built.forces[name] = mbs.CreateSpringDamper(
            name=name, itemNumbers=[built.bodies[f["body1"]], built.bodies[f["body2"]]],
            localPosition0=built.local(f["body1"], f["point1"]),
            localPosition1=built.local(f["body2"], f["point2"]),
            referenceLength=f["free_length"] if kind == "spring_damper" else f["design_length"],
            stiffness=k, damping=c, show=show)
    elif kind in ("vertical_contact", "tyre"):
        _add_tyre(built, f, _road_holder(built, f, inputs, roads), show)
    elif kind == "anti_roll_bar":
        _add_anti_roll_bar(built, f, show)
    else:
        raise ValueError(f"unsupported force type {kind!r}")


def _add_tyre(built: Built, f: dict, road: list, show: bool):
    """Point-follower tyre at W against a ground post under W0 (see the module docstring)."""
    vertical = f["type"] == "vertical_contact"
    kt = f["stiffness"] if vertical else f["vertical_stiffness"]
    nt = f["damping"] if vertical else f["vertical_damping"]
    kh = 0.0 if vertical else f["horizontal_stiffness"]
    nh = 0.0 if vertical else f["horizontal_damping"]
    r0, unilateral = f["free_radius"], f["unilateral"]
    w0 = f["point"]

    def force(mbs_, t, item, u, v, k, d, offset):
        # u = p_W - (x_W0, y_W0, 0), v its rate. Exudyn applies -f to marker 1 (the wheel).
        z_road, dz_road = road[0](t)
        fz = kt * (r0 - (u[2] - z_road)) + nt * (dz_road - v[2])
        if unilateral and fz < 0.0:
            fz = 0.0
        return [kh * u[0] + nh * v[0], kh * u[1] + nh * v[1], -fz]

    built.forces[f["name"]] = built.mbs.CreateCartesianSpringDamper(
        name=f["name"], itemNumbers=[built.ground, built.bodies[f["body"]]],
        localPosition0=[w0[0], w0[1], 0.0], localPosition1=built.local(f["body"], w0),
        stiffness=[kh, kh, kt], damping=[nh, nh, nt], springForceUserFunction=force, show=show)


def _add_anti_roll_bar(built: Built, f: dict, show: bool):
    """Six vertical pair springs realising V = rate/4 (s_L - s_R)^2 (see the module docstring)."""
    wl = (f["left_body"], f["left_point"])
    wr = (f["right_body"], f["right_point"])
    cl = (f["chassis"], f["left_point"])
    cr = (f["chassis"], f["right_point"])
    half = 0.5 * f["rate"]
    pairs = [(wl, cl, half), (wr, cr, half), (wl, wr, half), (cl, cr, half),
             (wl, cr, -half), (cl, wr, -half)]
    items = []
    for i, ((b0, p0), (b1, p1), k) in enumerate(pairs):
        items.append(built.mbs.CreateCartesianSpringDamper(
            name=f"{f['name']}.{i}", itemNumbers=[built.bodies[b0], built.bodies[b1]],
            localPosition0=built.local(b0, p0), localPosition1=built.local(b1, p1),
            stiffness=[0.0, 0.0, k], offset=list(np.asarray(p1) - np.asarray(p0)), show=show))
    built.forces[f["name"]] = items
