"""Read a mechanism file of the project's JSON format (``docs/mechanism_format.md``).

This is the Exudyn reference's own reading of the format, written from the format document and
sharing no code with the Rust engine. It resolves point names to global design coordinates,
fills the documented defaults and rejects unknown keys, unknown names and unsupported element
types with the JSON path of the offending entry (``forces[3].body2: unknown body "uper_arm"``).

It reads the subset the Exudyn models need: rigid bodies; spherical, revolute, cylindrical,
prismatic, fixed and distance joints; linear spring_damper, vertical_contact, cvsa_damper (model
"linear"), tyre and anti_roll_bar forces; gravity; road signals of type input, constant and
cosine_step.
"""
from __future__ import annotations

import copy
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

PROJECT_ROOT = Path(__file__).resolve().parents[2]
MECHANISM_DIR = PROJECT_ROOT / "mechanisms"

TOP_KEYS = {"name", "description", "gravity", "points", "inputs", "bodies", "joints", "forces",
            "initial", "solver"}
BODY_KEYS = {"name", "mass", "inertia", "inertia_products", "position", "rotation_xyz",
             "velocity", "angular_velocity"}
JOINT_KEYS = {
    "spherical": {"point"},
    "revolute": {"point", "axis"},
    "cylindrical": {"point", "axis"},
    "prismatic": {"point", "axis"},
    "fixed": {"point"},
    "distance": {"point1", "point2", "length"},
}
FORCE_KEYS = {
    "spring_damper": {"body1", "point1", "body2", "point2", "stiffness", "damping", "free_length"},
    "cvsa_damper": {"body1", "point1", "body2", "point2", "model", "linear_damping", "current",
                    "valve_time_constant", "design_length", "map", "hydraulic"},
    "vertical_contact": {"body", "point", "stiffness", "damping", "free_radius", "road",
                         "unilateral"},
    "tyre": {"body", "point", "vertical_stiffness", "vertical_damping", "free_radius",
             "horizontal_stiffness", "horizontal_damping", "road", "unilateral"},
    "anti_roll_bar": {"chassis", "left_body", "left_point", "right_body", "right_point", "rate"},
}
#: keys of a force element that name a body, and the point key that belongs to each
FORCE_BODY_POINTS = {"body1": "point1", "body2": "point2", "body": "point",
                     "left_body": "left_point", "right_body": "right_point", "chassis": None}
SIGNAL_KEYS = {
    "input": {"name"},
    "constant": {"value"},
    "cosine_step": {"start", "duration", "height"},
}
REQUIRED = {
    "spring_damper": {"stiffness"},
    "cvsa_damper": {"model"},
    "vertical_contact": {"stiffness", "free_radius", "road"},
    "tyre": {"vertical_stiffness", "free_radius", "road"},
    "anti_roll_bar": {"rate"},
}


class MechanismError(ValueError):
    """A mechanism file the reference cannot read (message starts with the JSON path)."""


def _fail(path: str, message: str):
    raise MechanismError(f"{path}: {message}")


def _check_keys(path: str, entry: dict, allowed: set):
    for k in entry:
        if k not in allowed:
            _fail(f"{path}.{k}", "unknown key")


def _typed(path: str, entry: dict, table: dict, what: str, common: set) -> str:
    """The entry's type, checked against ``table`` (type -> its own keys), and its keys."""
    kind = entry.get("type")
    if kind not in table:
        _fail(f"{path}.type", f"{what} type {kind!r} is not supported by the Exudyn reference "
                              f"(supported: {sorted(table)})")
    _check_keys(path, entry, common | table[kind])
    return kind


def _vec3(path: str, v) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        _fail(path, f"expected [x, y, z], got {v!r}")
    return a


def _positive(path: str, v) -> float:
    if not isinstance(v, (int, float)) or not v > 0:
        _fail(path, f"must be a positive number, got {v!r}")
    return float(v)


def rotation_xyz(angles) -> np.ndarray:
    """A = Rx(a) Ry(b) Rz(c) (Cardan/Bryant angles, body to global)."""
    a, b, c = angles
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return rx @ ry @ rz


@dataclass
class Body:
    name: str
    mass: float
    inertia: np.ndarray            # 3x3 about the CoM, body axes
    position: np.ndarray           # CoM, global, design
    rotation: np.ndarray           # body -> global at design
    velocity: np.ndarray
    angular_velocity: np.ndarray   # global

    def local(self, p) -> np.ndarray:
        """Body-fixed coordinates of the global design point p."""
        return self.rotation.T @ (np.asarray(p, float) - self.position)


@dataclass
class Mechanism:
    name: str
    description: str
    gravity: np.ndarray | None
    points: dict
    inputs: list
    bodies: list
    joints: list                  # dicts, points resolved to numpy arrays, axes normalised
    forces: list                  # dicts, points resolved, defaults filled
    static_equilibrium: bool = False
    max_step: float = 1e-3
    source: Path | None = field(default=None, repr=False)

    def body(self, name: str) -> Body:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(f"no body {name!r}")

    def force(self, name: str) -> dict:
        for f in self.forces:
            if f["name"] == name:
                return f
        raise KeyError(f"no force element {name!r}")

    def joint(self, name: str) -> dict:
        for j in self.joints:
            if j["name"] == name:
                return j
        raise KeyError(f"no joint {name!r}")

    def copy(self) -> "Mechanism":
        return copy.deepcopy(self)


def mechanism_path(name: str) -> Path:
    """``mechanisms/<name>`` of this project (``.json`` added when missing)."""
    p = Path(name)
    if p.suffix != ".json":
        p = p.with_suffix(".json")
    return p if p.is_absolute() else MECHANISM_DIR / p


def load_mechanism(name_or_path) -> Mechanism:
    """Read and check a mechanism file (a name in ``mechanisms/`` or a path)."""
    p = Path(name_or_path)
    path = p if p.is_file() else mechanism_path(str(name_or_path))
    with open(path) as f:
        raw = json.load(f)
    mech = parse_mechanism(raw)
    mech.source = path
    return mech


def parse_mechanism(raw: dict) -> Mechanism:
    _check_keys("", raw, TOP_KEYS)
    points = {k: _vec3(f"points.{k}", v) for k, v in raw.get("points", {}).items()}
    inputs = list(raw.get("inputs", []))

    def point(path, v):
        if isinstance(v, str):
            if v not in points:
                _fail(path, f"unknown point {v!r}")
            return points[v].copy()
        return _vec3(path, v)

    names = set()

    def unique(path, name):
        if not isinstance(name, str) or not name:
            _fail(path, "a non-empty name is required")
        if name in names or name == "ground":
            _fail(path, f"duplicate or reserved name {name!r}")
        names.add(name)

    bodies = []
    for i, b in enumerate(raw["bodies"]):
        path = f"bodies[{i}]"
        _check_keys(path, b, BODY_KEYS)
        unique(f"{path}.name", b.get("name"))
        inertia = [_positive(f"{path}.inertia[{k}]", v) for k, v in enumerate(b["inertia"])]
        ixy, ixz, iyz = b.get("inertia_products", [0.0, 0.0, 0.0])
        tensor = np.array([[inertia[0], ixy, ixz], [ixy, inertia[1], iyz], [ixz, iyz, inertia[2]]])
        bodies.append(Body(name=b["name"], mass=_positive(f"{path}.mass", b["mass"]),
                           inertia=tensor, position=_vec3(f"{path}.position", b["position"]),
                           rotation=rotation_xyz(_vec3(f"{path}.rotation_xyz",
                                                       b.get("rotation_xyz", [0, 0, 0]))),
                           velocity=_vec3(f"{path}.velocity", b.get("velocity", [0, 0, 0])),
                           angular_velocity=_vec3(f"{path}.angular_velocity",
                                                  b.get("angular_velocity", [0, 0, 0]))))
    body_names = {b.name for b in bodies} | {"ground"}

    def body_ref(path, v):
        if v not in body_names:
            _fail(path, f"unknown body {v!r}")
        return v

    joints = []
    for i, j in enumerate(raw.get("joints", [])):
        path = f"joints[{i}]"
        kind = _typed(path, j, JOINT_KEYS, "joint", {"type", "name", "body1", "body2"})
        unique(f"{path}.name", j.get("name"))
        e = {"type": kind, "name": j["name"], "body1": body_ref(f"{path}.body1", j["body1"]),
             "body2": body_ref(f"{path}.body2", j["body2"])}
        for k in JOINT_KEYS[kind] - {"axis", "length"}:
            e[k] = point(f"{path}.{k}", j[k])
        if "axis" in JOINT_KEYS[kind]:
            a = _vec3(f"{path}.axis", j["axis"])
            if np.linalg.norm(a) == 0:
                _fail(f"{path}.axis", "zero axis")
            e["axis"] = a / np.linalg.norm(a)
        if kind == "distance":
            design = float(np.linalg.norm(e["point2"] - e["point1"]))
            e["length"] = _positive(f"{path}.length", j.get("length", design))
        joints.append(e)

    forces = []
    for i, f in enumerate(raw.get("forces", [])):
        path = f"forces[{i}]"
        kind = _typed(path, f, FORCE_KEYS, "force", {"type", "name"})
        for k in REQUIRED[kind]:
            if k not in f:
                _fail(f"{path}.{k}", "missing")
        unique(f"{path}.name", f.get("name"))
        e = dict(f)
        for bkey, pkey in FORCE_BODY_POINTS.items():
            if bkey in f:
                body_ref(f"{path}.{bkey}", f[bkey])
                if pkey is not None:
                    e[pkey] = point(f"{path}.{pkey}", f[pkey])
        if "road" in f:
            e["road"] = _signal(f"{path}.road", f["road"], inputs)
        if kind in ("spring_damper", "cvsa_damper"):
            e.setdefault("damping", 0.0)
            e.setdefault("design_length", float(np.linalg.norm(e["point2"] - e["point1"])))
            e.setdefault("free_length", e["design_length"])
        if kind == "cvsa_damper" and f["model"] != "linear":
            _fail(f"{path}.model", f"the Exudyn reference models only \"linear\", not {f['model']!r}")
        if kind in ("vertical_contact", "tyre"):
            e.setdefault("unilateral", kind == "tyre")
            for k in ("damping", "vertical_damping", "horizontal_stiffness", "horizontal_damping"):
                if k in FORCE_KEYS[kind]:
                    e.setdefault(k, 0.0)
        forces.append(e)

    initial = raw.get("initial", {})
    _check_keys("initial", initial, {"assemble", "static_equilibrium"})
    solver = raw.get("solver", {})
    _check_keys("solver", solver, {"max_step"})
    gravity = raw.get("gravity")
    return Mechanism(name=raw.get("name", ""), description=raw.get("description", ""),
                     gravity=None if gravity is None else _vec3("gravity", gravity),
                     points=points, inputs=inputs, bodies=bodies, joints=joints, forces=forces,
                     static_equilibrium=bool(initial.get("static_equilibrium", False)),
                     max_step=_positive("solver.max_step", solver.get("max_step", 1e-3)))


def _signal(path: str, s: dict, inputs: list) -> dict:
    kind = _typed(path, s, SIGNAL_KEYS, "signal", {"type"})
    if kind == "input" and s.get("name") not in inputs:
        _fail(f"{path}.name", f"input {s.get('name')!r} is not declared in \"inputs\"")
    return dict(s)
