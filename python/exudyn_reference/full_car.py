"""Exudyn model of the full car, built only from the project's ``mechanisms/full_car.json``.

Independent reference for the Rust engine's full car: the file is read by ``mechanism.py`` and
built item by item by ``build.py`` (13 rigid bodies on Rxyz nodes; per corner revolute joints at a
and c, spherical joints at d and b, the tie rod as a distance constraint, coil spring and linear
damper along S1-S4, the point-follower tyre; two anti-roll bars; gravity). Nothing is shared with
the Rust implementation.

Road inputs: per corner a time table (t, z, dz) on a uniform grid, interpolated by cubic Hermite
polynomials (``HermiteRoad``) inside Exudyn's tyre user functions.

Signals (names of the agreed car format), on the requested output grid:

* ``a_body_<c>``: vertical (global z) acceleration of the chassis point S1 of corner c
* ``v_rattle_<c>``, ``rattle_<c>``: dL/dt and L - design length of the coil-over S1-S4
  (extension positive)
* ``F_tyre_<c>``: vertical tyre force Fz (>= 0, the force the user function applied)
* ``heave`` (chassis CoG z minus its design value), ``roll``, ``pitch`` (Rxyz angles about x and
  y, the chassis node's rotation coordinates), each with ``_dot`` and ``_ddot`` (first and second
  time derivatives: the node's coordinate rates and accelerations)

Solver: Exudyn's generalised-alpha (index 3, spectral radius 0.9), fixed step ``h`` and Newton
tolerances ``newton`` = (relative, absolute) as parameters; ``VALIDATION_STEP`` and
``VALIDATION_NEWTON`` are the converged settings of the tests.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
from exudyn.itemInterface import SensorBody, SensorNode, SensorObject

from .build import Built, build
from .linearise import constrained_modes
from .mechanism import Mechanism, load_mechanism
from .road import HermiteRoad
from .runner import REFERENCE_NEWTON, SPECTRAL_RADIUS, solver_settings

MECHANISM = "full_car.json"
CORNERS = ("FL", "FR", "RL", "RR")
CHASSIS = "chassis"
#: step and Newton tolerances of the validation runs (halving the step changes the signals of a
#: 1 cm, 2 Hz sine run by < 1e-5 of their dynamic RMS, see the test module; Exudyn's default
#: tolerances move them by 4e-7 and run about 15 % faster)
VALIDATION_STEP = 2.5e-4
VALIDATION_NEWTON = REFERENCE_NEWTON
CORNER_SIGNALS = ("a_body", "v_rattle", "rattle", "F_tyre")
BODY_SIGNALS = tuple(f"{n}{d}" for n in ("heave", "roll", "pitch") for d in ("", "_dot", "_ddot"))
SIGNALS = tuple(f"{s}_{c}" for s in CORNER_SIGNALS for c in CORNERS) + BODY_SIGNALS
#: Exudyn's linear solvers for ``simulate_full_car`` (equally fast on this car within the noise)
LINEAR_SOLVERS = {"dense": exu.LinearSolverType.EXUdense, "sparse": exu.LinearSolverType.EigenSparse}
#: chassis node coordinate index of each body signal
BODY_COORDINATE = {"heave": 2, "roll": 3, "pitch": 4}


def flat_road(t):
    return 0.0, 0.0


@dataclass
class FullCarModel:
    """The built Exudyn car with its sensors."""
    built: Built
    mech: Mechanism
    sensors: dict = field(default_factory=dict)

    @property
    def mbs(self):
        return self.built.mbs

    def tyre(self, corner: str):
        return self.built.forces[f"{corner}.tyre"]

    def spring(self, corner: str):
        return self.built.forces[f"{corner}.spring"]


def build_full_car(roads: dict | None = None, mech: Mechanism | None = None,
                   sensors: bool = True) -> FullCarModel:
    """Build and assemble the car. ``roads``: corner -> callable t -> (z, dz) (default flat)."""
    mech = mech if mech is not None else load_mechanism(MECHANISM)
    roads = roads or {}
    unknown = set(roads) - set(CORNERS)
    if unknown:
        raise KeyError(f"unknown corners {sorted(unknown)}; expected {CORNERS}")
    built = build(mech, inputs={f"{c}.z_road": roads.get(c, flat_road) for c in CORNERS})
    model = FullCarModel(built=built, mech=mech)
    if sensors:
        _add_sensors(model)
    built.mbs.Assemble()
    return model


def _add_sensors(model: FullCarModel):
    mbs, b, S = model.mbs, model.built, model.sensors
    ot = exu.OutputVariableType
    kw = dict(storeInternal=True, writeToFile=False)
    node = b.nodes[CHASSIS]
    for name, var in (("q", ot.Coordinates), ("q_t", ot.Coordinates_t),
                      ("q_tt", ot.Coordinates_tt)):
        S[name] = mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=var, **kw))
    for c in CORNERS:
        s1 = b.local(CHASSIS, model.mech.points[f"{c}.S1"])
        S[f"a_S1_{c}"] = mbs.AddSensor(SensorBody(bodyNumber=b.bodies[CHASSIS], localPosition=s1,
                                                  outputVariableType=ot.Acceleration, **kw))
        for name, var in (("L", ot.Distance), ("d", ot.Displacement), ("v", ot.Velocity)):
            S[f"{name}_{c}"] = mbs.AddSensor(SensorObject(objectNumber=model.spring(c),
                                                          outputVariableType=var, **kw))
        S[f"F_{c}"] = mbs.AddSensor(SensorObject(objectNumber=model.tyre(c),
                                                 outputVariableType=ot.Force, **kw))


def freeze_roads(model: FullCarModel, t: float):
    """Hold every road at its height at time t with zero rate; returns the previous roads."""
    saved = {}
    for c in CORNERS:
        holder = model.built.road_fn[f"{c}.tyre"]
        saved[c] = holder[0]
        z, _ = holder[0](t)
        holder[0] = (lambda z_: (lambda tau: (z_, 0.0)))(z)
    return saved


def restore_roads(model: FullCarModel, saved: dict):
    for c, fn in saved.items():
        model.built.road_fn[f"{c}.tyre"][0] = fn


def solve_static(model: FullCarModel, t_road: float = 0.0, tolerance: float = 1e-12):
    """Exudyn's static solve with the roads frozen at t_road; the result becomes the initial state."""
    saved = freeze_roads(model, t_road)
    try:
        ss = solver_settings(1.0, 1.0, 1.0, static=True)
        ss.staticSolver.newton.relativeTolerance = tolerance
        ss.staticSolver.newton.absoluteTolerance = tolerance
        if not model.mbs.SolveStatic(ss, updateInitialValues=True):
            raise RuntimeError("Exudyn static solver failed")
    finally:
        restore_roads(model, saved)


@dataclass
class StaticState:
    max_displacement: float     # max |q - q_design| over all ODE2 coordinates [m, rad]
    q: np.ndarray
    tyre_force: dict            # corner -> Fz [N]
    spring_compression: dict    # corner -> coil spring compression force [N]
    multipliers: np.ndarray


def static_state(model: FullCarModel | None = None) -> StaticState:
    """Static equilibrium on a flat road, solved from the design position."""
    model = model if model is not None else build_full_car(sensors=False)
    solve_static(model)
    mbs = model.mbs
    cfg = exu.ConfigurationType.Initial
    q = np.array(mbs.systemData.GetODE2Coordinates(cfg))
    ot, cur = exu.OutputVariableType, exu.ConfigurationType.Current
    tyre, spring = {}, {}
    for c in CORNERS:
        tyre[c] = -float(mbs.GetObjectOutput(model.tyre(c), ot.Force, cur)[2])
        f = np.asarray(mbs.GetObjectOutput(model.spring(c), ot.Force, cur))
        d = np.asarray(mbs.GetObjectOutput(model.spring(c), ot.Displacement, cur))
        spring[c] = -float(f @ d) / float(np.linalg.norm(d))
    return StaticState(max_displacement=float(np.abs(q).max()), q=q, tyre_force=tyre,
                       spring_compression=spring,
                       multipliers=np.array(mbs.systemData.GetAECoordinates(cfg)))


@dataclass
class Mode:
    frequency: float            # undamped [Hz]
    label: str                  # heave, pitch, roll, longitudinal, lateral, yaw,
                                # front_hop, front_tramp, rear_hop, rear_tramp
    shares: dict                # kinetic-energy share of each group of motion


def classify(model: FullCarModel, shape: np.ndarray, mass: np.ndarray) -> tuple[str, dict]:
    """Label a mode by the group of motion holding most of its kinetic energy.

    Groups: the six chassis coordinates (x, y, z, roll, pitch, yaw) and the front and rear wheel
    assemblies (knuckle and arms); a wheel mode is a hop when its left and right knuckles move
    vertically in phase and a tramp when they move in opposite phase."""
    mbs, b = model.mbs, model.built
    energy = shape * (mass @ shape)
    total = float(energy.sum())
    i0 = mbs.GetNodeODE2Index(b.nodes[CHASSIS])
    names = ("longitudinal", "lateral", "heave", "roll", "pitch", "yaw")
    shares = {n: float(energy[i0 + k]) / total for k, n in enumerate(names)}
    kind = {}
    for axle, corners in (("front", ("FL", "FR")), ("rear", ("RL", "RR"))):
        e = 0.0
        for c in corners:
            for part in ("lower_arm", "upper_arm", "knuckle"):
                j = mbs.GetNodeODE2Index(b.nodes[f"{c}.{part}"])
                e += float(energy[j:j + 6].sum())
        shares[axle] = e / total
        z = [shape[mbs.GetNodeODE2Index(b.nodes[f"{c}.knuckle"]) + 2] for c in corners]
        kind[axle] = "hop" if z[0] * z[1] > 0 else "tramp"
    label = max(shares, key=shares.get)
    if label in kind:
        label = f"{label}_{kind[label]}"
    return label, shares


def modes(model: FullCarModel | None = None) -> list[Mode]:
    """Undamped modes of the car linearised at its static equilibrium on a flat road."""
    model = model if model is not None else build_full_car(sensors=False)
    solve_static(model)
    ss = solver_settings(1.0, 1.0, 1.0, static=True)
    w2, shapes, mass, _ = constrained_modes(model.mbs, ss)
    out = []
    for k in range(w2.size):
        label, shares = classify(model, shapes[:, k], mass)
        out.append(Mode(frequency=float(np.sqrt(max(w2[k], 0.0)) / (2 * np.pi)), label=label,
                        shares=shares))
    return out


def simulate_full_car(roads: dict, t_out, h: float = VALIDATION_STEP,
                      newton: tuple = VALIDATION_NEWTON, rho: float = SPECTRAL_RADIUS,
                      linear_solver: str = "dense") -> dict:
    """Run the car on four road time histories; return the signals on the grid ``t_out``.

    ``roads``: corner -> (t, z, dz) arrays on a uniform grid covering [0, t_out[-1]]
    (interpolated by cubic Hermite polynomials), or a road object with ``scalar(t) -> (z, dz)``
    (e.g. ``car_fmu.EmbeddedRoad.exact()``, the car FMUs' embedded road).
    ``t_out``: increasing output times in [0, t_end]; t_end = t_out[-1] must be a whole number
    of steps h. The run starts at the static equilibrium on the road heights at t = 0 (the file's
    ``initial.static_equilibrium``; the design position for a flat start) with zero velocity.
    ``linear_solver``: ``"dense"`` (Exudyn's EXUdense) or ``"sparse"`` (EigenSparse).
    Returns {'time', SIGNALS..., 'wall_time' and 'cpu_time' (of SolveDynamic only)}."""
    t_out = np.asarray(t_out, float)
    missing = set(CORNERS) - set(roads)
    if missing:
        raise KeyError(f"roads missing for {sorted(missing)}")
    t_end = float(t_out[-1])
    steps = int(round(t_end / h))
    if steps < 1 or abs(steps * h - t_end) > 1e-9 * max(1.0, t_end):
        raise ValueError(f"the last output time {t_end} is not a whole number of steps {h}")
    if t_out[0] < 0 or np.any(np.diff(t_out) <= 0):
        raise ValueError("output times must increase from t >= 0")
    tables = {c: roads[c] if hasattr(roads[c], "scalar") else
              HermiteRoad(*roads[c], name=f"{c}.z_road") for c in CORNERS}
    model = build_full_car({c: tables[c].scalar for c in CORNERS})
    if model.mech.static_equilibrium:
        solve_static(model, 0.0)
    ss = solver_settings(t_end, h, h, rho, newton=newton)
    ss.linearSolverType = LINEAR_SOLVERS[linear_solver]
    t0, c0 = _time.perf_counter(), _time.process_time()
    ok = model.mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    wall, cpu = _time.perf_counter() - t0, _time.process_time() - c0
    if not ok:
        raise RuntimeError("Exudyn dynamic solver failed")
    out = collect(model, t_out)
    out["wall_time"], out["cpu_time"] = wall, cpu
    return out


def collect(model: FullCarModel, t_out: np.ndarray) -> dict:
    """Signals from the stored sensor data, interpolated linearly to t_out (exact on step times)."""
    mbs, S = model.mbs, model.sensors

    def get(name, col):
        d = mbs.GetSensorStoredData(S[name])
        t, idx = np.unique(d[:, 0], return_index=True)   # the initial row can be stored twice
        return np.interp(t_out, t, d[idx, col])

    out = {"time": t_out}
    for c in CORNERS:
        out[f"a_body_{c}"] = get(f"a_S1_{c}", 3)
        length = get(f"L_{c}", 1)
        d = np.stack([get(f"d_{c}", k) for k in (1, 2, 3)])
        v = np.stack([get(f"v_{c}", k) for k in (1, 2, 3)])
        out[f"rattle_{c}"] = length - model.mech.force(f"{c}.spring")["design_length"]
        out[f"v_rattle_{c}"] = np.sum(d * v, axis=0) / length
        out[f"F_tyre_{c}"] = -get(f"F_{c}", 3)
    for name, k in BODY_COORDINATE.items():
        out[name] = get("q", 1 + k)
        out[f"{name}_dot"] = get("q_t", 1 + k)
        out[f"{name}_ddot"] = get("q_tt", 1 + k)
    return out
