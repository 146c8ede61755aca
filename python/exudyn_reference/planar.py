"""Exudyn counterpart of a planar mechanism file (the project's JSON mechanism format).

Reads the subset a planar mechanism uses: bodies (mass, inertia about z, position x, y,
rotation about z, velocity, angular velocity about z), revolute joints about z (named points or
coordinates) and gravity in the plane. Builds Exudyn's planar items, one ``NodeRigidBody2D`` +
``ObjectRigidBody2D`` per body and one ``ObjectJointRevolute2D`` per joint: two equations per
joint, so a planar loop carries none of the redundant out-of-plane equations the project's 3D
revolute joints have. Solved by generalised-alpha (index 3) with the sparse linear solver
(``EigenSparse``), the solver Exudyn recommends for larger systems.

    import exudyn_reference.planar as pl
    r = pl.simulate("mechanisms/four_bar_chain.json", t_end=1.0, h=1e-3, out_dt=1e-2)
    r["time"], r["angle"]["crank0"], r["position"]["coupler0"], r["wall_time"]
"""
from __future__ import annotations

import json
import time as _time
from pathlib import Path

import numpy as np

import exudyn as exu
import exudyn.itemInterface as ei

from .runner import EXUDYN_DEFAULT_NEWTON, solver_settings



def _point(spec: dict, p) -> np.ndarray:
    return np.asarray(spec.get("points", {})[p] if isinstance(p, str) else p, dtype=float)


def _check_planar(spec: dict) -> None:
    g = spec.get("gravity", [0.0, 0.0, 0.0])
    if abs(g[2]) > 0:
        raise ValueError("planar model: gravity must lie in the x-y plane")
    for b in spec["bodies"]:
        r = b.get("rotation_xyz", [0.0, 0.0, 0.0])
        if abs(r[0]) + abs(r[1]) > 0 or abs(b["position"][2]) > 0:
            raise ValueError(f"body {b['name']}: not in the x-y plane")
    for j in spec.get("joints", []):
        if j["type"] != "revolute" or list(j["axis"]) != [0.0, 0.0, 1.0]:
            raise ValueError(f"joint {j['name']}: only revolute joints about z are planar here")


def build(spec: dict):
    """(mbs, nodes by body name, SystemContainer) of the planar mechanism ``spec``."""
    _check_planar(spec)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(ei.ObjectGround())
    nodes, objects, pose = {}, {}, {}
    for b in spec["bodies"]:
        x, y = b["position"][0], b["position"][1]
        phi = b.get("rotation_xyz", [0.0, 0.0, 0.0])[2]
        v = b.get("velocity", [0.0, 0.0, 0.0])
        w = b.get("angular_velocity", [0.0, 0.0, 0.0])[2]
        n = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[x, y, phi],
                                           initialVelocities=[v[0], v[1], w]))
        o = mbs.AddObject(ei.ObjectRigidBody2D(physicsMass=b["mass"],
                                               physicsInertia=b["inertia"][2], nodeNumber=n))
        nodes[b["name"]], objects[b["name"]] = n, o
        pose[b["name"]] = (np.array([x, y]), phi)
    gravity = spec.get("gravity")
    if gravity is not None:
        for o in objects.values():
            m = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=o))
            mbs.AddLoad(ei.LoadMassProportional(markerNumber=m, loadVector=list(gravity)))

    def marker(body: str, p: np.ndarray):
        if body == "ground":
            return mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=ground,
                                                       localPosition=[p[0], p[1], 0.0]))
        c, phi = pose[body]
        rot = np.array([[np.cos(phi), np.sin(phi)], [-np.sin(phi), np.cos(phi)]])
        local = rot @ (p[:2] - c)
        return mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=objects[body],
                                                   localPosition=[local[0], local[1], 0.0]))

    for j in spec.get("joints", []):
        p = _point(spec, j["point"])
        mbs.AddObject(ei.ObjectJointRevolute2D(markerNumbers=[marker(j["body1"], p),
                                                              marker(j["body2"], p)]))
    mbs.Assemble()
    return mbs, nodes, sc


def settings(t_end: float, h: float, out_dt: float, newton=EXUDYN_DEFAULT_NEWTON):
    """The reference's generalised-alpha settings (``runner.solver_settings``), with the sparse
    linear solver."""
    ss = solver_settings(t_end, h, out_dt, newton=newton)
    ss.linearSolverType = exu.LinearSolverType.EigenSparse
    return ss


def simulate(path, t_end: float, h: float, out_dt: float, newton=EXUDYN_DEFAULT_NEWTON,
             bodies=None) -> dict:
    """Runs the mechanism file at ``path`` for ``t_end`` s at step ``h``; sensors every ``out_dt``
    on ``bodies`` (default: all). Returns time, per body position (x, y) and angle, and
    ``wall_time``, the time in ``SolveDynamic``."""
    spec = json.loads(Path(path).read_text())
    mbs, nodes, sc = build(spec)
    names = list(nodes) if bodies is None else list(bodies)
    sensors = {}
    for name in names:
        sensors[name] = mbs.AddSensor(ei.SensorNode(nodeNumber=nodes[name], storeInternal=True,
                                                    outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()
    ss = settings(t_end, h, out_dt, newton)
    t0 = _time.perf_counter()
    mbs.SolveDynamic(ss)
    wall = _time.perf_counter() - t0
    out = {"position": {}, "angle": {}, "wall_time": wall, "steps": ss.timeIntegration.numberOfSteps}
    for name, s in sensors.items():
        data = np.asarray(mbs.GetSensorStoredData(s))
        out["time"] = data[:, 0]
        # Coordinates are displacements from the reference coordinates.
        n = mbs.GetNode(nodes[name])
        ref = np.asarray(n["referenceCoordinates"])
        out["position"][name] = data[:, 1:3] + ref[:2]
        out["angle"][name] = data[:, 3] + ref[2]
    return out
