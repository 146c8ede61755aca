"""Run the Exudyn reference: dynamic simulation, static equilibrium, eigenvalues."""
from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np

import exudyn as exu

from .linearise import constrained_modes
from .model import Params, build_model, SPHERICAL_JOINTS
from .road import make_road

#: step size that met the < 0.05 % RMS step-halving criterion on all road cases
#: (generalised-alpha, rho_inf = 0.9; see ``step_convergence`` and the test
#: file). Halving 1e-3 -> 5e-4 changes a1 on iso_C by 0.094 % (fails);
#: 5e-4 -> 2.5e-4 changes every output on every case by <= 0.024 % (passes).
#: Convergence is cleanly second order. Outputs are sampled at 1 ms.
REFERENCE_STEP = 5e-4
OUTPUT_INTERVAL = 1e-3
SPECTRAL_RADIUS = 0.9

#: Newton (relative, absolute) tolerances of the dynamic solver. The reference is converged
#: tightly: the planar-identity and instability-growth checks resolve 1e-9 m and round-off-sized
#: perturbations. The speed benchmark runs Exudyn at its own defaults, which move a1 and the
#: tyre force by < 1e-6 of their RMS on the ISO road and cost it 20-30 % less time.
REFERENCE_NEWTON = (1e-10, 1e-12)
EXUDYN_DEFAULT_NEWTON = (1e-8, 1e-10)

OUTPUT_NAMES = ("z1", "v1", "a1", "z_wheel", "spring_length", "spring_force", "damper_force",
                "tyre_force", "travel", "constraint_violation")


def solver_settings(t_end: float, h: float, out_dt: float, rho: float = SPECTRAL_RADIUS,
              static: bool = False, newton: tuple = REFERENCE_NEWTON):
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = t_end
    ss.timeIntegration.numberOfSteps = int(round(t_end / h))
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.generalizedAlpha.spectralRadius = rho
    ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = True
    ss.timeIntegration.newton.relativeTolerance, ss.timeIntegration.newton.absoluteTolerance = newton
    ss.timeIntegration.newton.maxIterations = 25
    ss.timeIntegration.adaptiveStep = False
    ss.staticSolver.newton.relativeTolerance = 1e-12
    ss.staticSolver.newton.absoluteTolerance = 1e-12
    ss.staticSolver.verboseMode = 0
    ss.linearSolverType = exu.LinearSolverType.EXUdense
    ss.solutionSettings.writeSolutionToFile = False
    ss.solutionSettings.sensorsWritePeriod = out_dt
    ss.solutionSettings.writeInitialValues = True
    ss.displayStatistics = False
    ss.displayComputationTime = False
    return ss


def _road_of(road):
    return make_road(road) if isinstance(road, str) else road


def solve_static(model, t_road: float = 0.0):
    """Static equilibrium with the road frozen at ``t_road``; updates initial values."""
    import exudyn.utilities  # noqa: F401

    mbs = model.mbs
    # freeze the road for the static solver (its pseudo-time runs 0..1)
    orig = model.road_fn[0]
    zA, _ = orig(t_road)
    model.road_fn[0] = lambda t: (zA, 0.0)
    try:
        ss = solver_settings(1.0, 1.0, 1.0, static=True)
        ok = mbs.SolveStatic(ss, updateInitialValues=True)
    finally:
        model.road_fn[0] = orig
    if not ok:
        raise RuntimeError("Exudyn static solver failed")
    return ok


@dataclass
class StaticResult:
    z1: float
    z_wheel: float
    spring_length: float
    spring_force: float       # tension positive
    tyre_force: float         # push-up positive
    max_displacement: float   # max |q| of the ODE2 coordinates away from design
    q: np.ndarray
    travel: float = 0.0       # wheel centre relative to the chassis, bump positive, 0 at design
    reactions: dict = None    # reaction_<J>_<axis> as in ``joint_reactions``


def static_equilibrium(params: Params | dict | None = None, joint_a: str = "revolute",
                       mechanism: str | None = None, tyre_liftoff: bool = False) -> StaticResult:
    """Static solution on a flat road (``mechanism`` as in ``build_model``)."""
    if isinstance(params, dict):
        params = Params.from_mechanism(**params)
    p = params if params is not None else Params.from_mechanism()
    model = build_model(p, None, joint_a=joint_a, tyre_liftoff=tyre_liftoff, add_sensors=False,
                        mechanism=mechanism)
    solve_static(model)
    mbs = model.mbs
    ot = exu.OutputVariableType
    q = np.array(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Current))
    zW = mbs.GetObjectOutputBody(model.bodies[3], ot.Position, model.hp["W"] - model.com[3],
                                 exu.ConfigurationType.Current)[2]
    L = mbs.GetObjectOutput(model.spring, ot.Distance, exu.ConfigurationType.Current)
    Fvec = np.asarray(mbs.GetObjectOutput(model.spring, ot.Force, exu.ConfigurationType.Current))
    dvec = np.asarray(mbs.GetObjectOutput(model.spring, ot.Displacement, exu.ConfigurationType.Current))
    Fs = float(Fvec @ dvec) / float(np.ravel(L)[0])
    z1 = mbs.GetNodeOutput(model.nodes[1], ot.Position, exu.ConfigurationType.Current)[2]
    Ft = p.Kt * (p.R0 - zW)
    kind = {j: ot.Force if j in SPHERICAL_JOINTS else ot.ForceLocal for j in model.joints}
    cfg = exu.ConfigurationType.Current
    reactions = joint_reactions(
        model, lambda jn: np.reshape(mbs.GetObjectOutput(model.joints[jn], kind[jn], cfg), (1, 3)),
        lambda b: np.reshape(mbs.GetNodeOutput(model.nodes[b], ot.RotationMatrix, cfg), (1, 3, 3)),
        solver="static")
    travel = (zW - z1) - (model.hp["W"][2] - model.com[1][2])
    return StaticResult(z1=float(z1), z_wheel=float(zW), spring_length=float(np.ravel(L)[0]),
                        spring_force=float(np.ravel(Fs)[0]), tyre_force=float(Ft),
                        max_displacement=float(np.max(np.abs(q))), q=q, travel=float(travel),
                        reactions={k: float(v[0]) for k, v in reactions.items()})


def eigenvalues(params: Params | None = None, joint_a: str = "revolute",
                method: str = "exudyn"):
    """Signed omega^2 [1/s^2] of the constrained, undamped linearisation at the
    static equilibrium (Lagrange multipliers from the static solution).

    ``method='exudyn'``: ``mbs.ComputeODE2Eigenvalues(useAbsoluteValues=False)``
    as is. Its stiffness is the ODE2 Jacobian only, projected on the null space
    of the constraint Jacobian; it leaves out the geometric stiffness of the
    preloaded joints, d(Phi_q^T lambda)/dq at fixed lambda. With the 6.4 kN
    spring and 4.5 kN tyre preload this shifts the modes (heave 1.258 Hz
    instead of 1.247 Hz). The figures quoted with the model's specification are these.

    ``method='full'``: the same projection, with d(Phi_q^T lambda)/dq added to
    the stiffness (central differences of Exudyn's own constraint Jacobian).
    This is the complete linearisation (``linearise.constrained_modes``). For the
    planar modes it reproduces the analytic frequencies (the exact Hessian of the
    potential in the two planar coordinates) to 1e-8.
    """
    p = params if params is not None else Params.from_mechanism()
    model = build_model(p, None, joint_a=joint_a, add_sensors=False)
    solve_static(model)
    ss = solver_settings(1.0, 1.0, 1.0, static=True)
    mbs = model.mbs
    if method == "exudyn":
        ev, _ = mbs.ComputeODE2Eigenvalues(ss, useAbsoluteValues=False,
                                           ignoreAlgebraicEquations=False)
        return np.sort(np.real(np.asarray(ev)))
    if method != "full":
        raise ValueError("method must be 'exudyn' or 'full'")
    return constrained_modes(mbs, ss)[0]


def growth_rate(joint_a: str = "cylindrical", t_end: float = 1.2, h: float = 1e-3,
                perturbation: float = 1e-9, lo: float = 1e-7, hi: float = 1e-4):
    """Time-domain check of the out-of-plane neutral mode on a flat road.

    Starts at the design position with a knuckle spin-rate perturbation
    ``perturbation`` [rad/s] and fits the exponential growth of the knuckle
    lateral/spin motion between amplitudes ``lo`` and ``hi``. Returns
    (sigma [1/s] or None, time the spin angle passes 1 mrad or None, result).
    sigma^2 approximates -omega^2 of the unstable mode.
    """
    res = simulate("static", t_end, h, joint_a=joint_a, spin_perturbation=perturbation)
    t = res["time"]
    a = np.abs(res["knuckle_rot_z"])
    sel = (a > lo) & (a < hi)
    sigma = None
    if sel.sum() > 20:
        sigma = float(np.polyfit(t[sel], np.log(a[sel]), 1)[0])
    big = np.nonzero((a > 1e-3) | (np.abs(res["lower_arm_x"]) > 1e-3))[0]
    t_1mrad = float(t[big[0]]) if big.size else None
    return sigma, t_1mrad, res


def simulate(road="step", t_end: float = 3.0, h: float = REFERENCE_STEP,
             params: Params | dict | None = None, joint_a: str = "revolute",
             tyre_liftoff: bool = False, initial: str = "design",
             out_dt: float = OUTPUT_INTERVAL, rho: float = SPECTRAL_RADIUS,
             spin_perturbation: float = 0.0, return_model: bool = False,
             newton: tuple = REFERENCE_NEWTON, mechanism: str | None = None,
             reactions: bool = False):
    """Simulate the quarter car; return dict of numpy arrays on the grid k*out_dt.

    ``initial='design'``: start at the design position with zero velocity
    (the spec's initial condition; a static equilibrium for the spec
    parameters). ``initial='static'``: start at the static equilibrium of the
    given parameters on the road height z_A(0). ``mechanism``, ``reactions``: see
    ``build_model``; with ``reactions`` the result has ``reaction_<J>_<axis>`` (the force the
    joint applies to its second body, global axes), the bodies' CoG accelerations
    ``acc1``..``acc4`` (n x 3) and the unit vector S1 -> S4 ``spring_direction`` (n x 3).
    Keys: time, z_road, dz_road and ``OUTPUT_NAMES``; plus 'wall_time' [s]
    (time spent in mbs.SolveDynamic) and monitors of out-of-plane motion.
    """
    road = _road_of(road)
    if isinstance(params, dict):
        params = Params.from_mechanism(**params)
    p = params if params is not None else Params.from_mechanism()
    ratio = out_dt / h
    if abs(ratio - round(ratio)) > 1e-9:
        raise ValueError("out_dt must be an integer multiple of h")
    model = build_model(p, road, joint_a=joint_a, tyre_liftoff=tyre_liftoff,
                        sensor_period=out_dt, mechanism=mechanism, reactions=reactions)
    mbs = model.mbs
    if initial == "static":
        solve_static(model, 0.0)
    elif initial != "design":
        raise ValueError("initial must be 'design' or 'static'")
    if spin_perturbation:
        # initial knuckle spin rate about z (Rxyz angle rate, body 3)
        sd = mbs.systemData
        cfg = exu.ConfigurationType.Initial
        v = np.array(sd.GetODE2Coordinates_t(cfg))
        v[mbs.GetNodeODE2Index(model.nodes[3]) + 5] += spin_perturbation
        sd.SetODE2Coordinates_t(list(v), cfg)

    ss = solver_settings(t_end, h, out_dt, rho, newton=newton)
    t0 = _time.perf_counter()
    ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    wall = _time.perf_counter() - t0
    if not ok:
        raise RuntimeError("Exudyn dynamic solver failed")

    res = collect(model, t_end, out_dt)
    res["wall_time"] = wall
    if return_model:
        res["model"] = model
    return res


def collect(model, t_end, out_dt):
    mbs, S, p, hp = model.mbs, model.sensors, model.params, model.hp
    n = int(round(t_end / out_dt))
    tg = np.arange(n + 1) * out_dt

    def get(name, col):
        d = mbs.GetSensorStoredData(S[name])
        t = d[:, 0]
        # drop duplicate time rows (initial values can be written twice)
        t, idx = np.unique(np.round(t / out_dt * 1e6) / 1e6 * out_dt, return_index=True)
        if t.size == tg.size and np.allclose(t, tg, atol=1e-9):
            return d[idx, col]
        return np.interp(tg, d[idx, 0], d[idx, col])

    zA, dzA = model.road(tg)
    out = {"time": tg, "z_road": np.asarray(zA, float), "dz_road": np.asarray(dzA, float)}
    out["z1"] = get("p1", 3)
    out["v1"] = get("v1", 3)
    out["a1"] = get("a1", 3)
    out["z_wheel"] = get("pW", 3)
    vW = get("vW", 3)
    out["v_wheel"] = vW
    out["spring_length"] = get("L", 1)
    # scalar tension = F_vec . (p_S4 - p_S1) / L  (tension positive), of the spring element and
    # of the damper element on the same line (0 when the file's spring carries the damping)
    dvec = np.stack([get("dS", i) for i in (1, 2, 3)])
    for key, sensor in (("spring_force", "Fs"), ("damper_force", "Fd")):
        if sensor in S:
            fvec = np.stack([get(sensor, i) for i in (1, 2, 3)])
            out[key] = np.sum(fvec * dvec, axis=0) / out["spring_length"]
        else:
            out[key] = np.zeros_like(tg)
    Fz = p.Kt * (p.R0 - (out["z_wheel"] - out["z_road"])) + p.Nt * (out["dz_road"] - vW)
    if model.tyre_liftoff:
        Fz = np.maximum(Fz, 0.0)
    out["tyre_force"] = Fz
    # wheel travel relative to the body, bump positive, zero at design
    out["travel"] = (out["z_wheel"] - out["z1"]) - (hp["W"][2] - model.com[1][2])

    # constraint violation: max over joints of |constrained relative displacement|
    # [m] and |constrained relative rotation| [rad] (Exudyn joint outputs)
    viol = np.zeros_like(tg)
    for jn in model.joints:
        free = model.joint_free[jn]
        for i in range(3):
            if i in free:
                continue
            viol = np.maximum(viol, np.abs(get(f"{jn}_disp", 1 + i)))
        if f"{jn}_rot" in S:
            for i in range(3):
                if 3 + i in free:
                    continue
                viol = np.maximum(viol, np.abs(get(f"{jn}_rot", 1 + i)))
    out["constraint_violation"] = viol
    if "acc1" in S:
        for i in (1, 2, 3, 4):
            out[f"acc{i}"] = np.stack([get(f"acc{i}", c) for c in (1, 2, 3)], axis=1)
        out["spring_direction"] = dvec.T / out["spring_length"][:, None]    # S1 -> S4
        out.update(joint_reactions(
            model, lambda jn: np.stack([get(f"{jn}_F", c) for c in (1, 2, 3)], axis=1),
            lambda b: np.stack([get(f"R{b}", 1 + c) for c in range(9)], axis=1).reshape(-1, 3, 3)))
    out["knuckle_x"] = get("p3", 1)
    out["lower_arm_x"] = get("p4", 1)
    out["knuckle_rot_z"] = get("rot3", 3)
    return out


#: Sign that turns Exudyn's joint force output into the force on the joint's second body (the
#: body of marker 1): the static and the dynamic solver report their Lagrange multipliers with
#: opposite signs (measured on a body hanging from the ground by a spherical joint, the ground as
#: marker 0, gravity -10 N: Force (0, 0, +10) after SolveStatic, (0, 0, -10) after SolveDynamic
#: with generalised-alpha; both flip with the marker order).
REACTION_SIGN = {"static": 1.0, "dynamic": -1.0}


def joint_reactions(model, force, rotation, solver="dynamic"):
    """The joints' reaction forces in the FMU's convention: ``reaction_<J>_<x|y|z>``, the force
    the joint applies to its second body (the file's ``body2``, Exudyn's marker 1), global axes.

    ``force(joint key)``: Exudyn's force output of the joint, shape (n, 3); ``rotation(body
    number)``: that body's rotation matrices, shape (n, 3, 3). Spherical joints (J3, J4) give the force as ``Force`` in global axes. Generic joints
    (J1, J2, J5) give it as ``ForceLocal`` in the frame of marker 0: global at design, then
    turning with the first body, so it is rotated to global axes by that body's rotation matrix
    (the ground for J1, the chassis for J2, which only translates, and the lower arm for J5).
    Then ``REACTION_SIGN[solver]``. ``test_exudyn_reactions_balance_every_body`` checks the
    mapping by Newton's law on each of the four bodies, ``test_exudyn_static_reactions`` the
    static one against the hand calculation of the joints' loads."""
    out = {}
    for jn in model.joints:
        f = force(jn)
        b = model.joint_first[jn]
        if jn not in SPHERICAL_JOINTS and b:
            f = np.einsum("nij,nj->ni", rotation(b), f)
        for c, axis in enumerate("xyz"):
            out[f"reaction_{jn}_{axis}"] = REACTION_SIGN[solver] * f[:, c]
    return out


def rms(x):
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x * x)))


def relative_rms_error(test, ref, static=None):
    """RMS(test - ref) / RMS(ref - static): error relative to the dynamic part.

    ``static``: the static value of the signal (None: use ref[0])."""
    ref = np.asarray(ref, float)
    base = ref - (ref[0] if static is None else static)
    den = rms(base)
    return rms(np.asarray(test, float) - ref) / den if den > 0 else float("inf")


def step_convergence(road="sine_10Hz", t_end=2.0, h0=1e-3, levels=4,
                     keys=("z1", "a1", "z_wheel", "spring_force", "tyre_force"), **kw):
    """Halve the step from h0; return list of (h, {key: rel. RMS change vs h/2}, wall)."""
    hs = [h0 / 2 ** i for i in range(levels)]
    runs = [simulate(road, t_end, h, **kw) for h in hs]
    table = []
    for i in range(len(hs) - 1):
        errs = {k: relative_rms_error(runs[i][k], runs[i + 1][k]) for k in keys}
        table.append((hs[i], errs, runs[i]["wall_time"]))
    return table, runs
