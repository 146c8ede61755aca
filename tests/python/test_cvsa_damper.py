"""CvsaDamper FMU against an independent Python implementation of its physics
(`cvsa_reference.py`, written from the specification).

Timing found in fmpy's CS loop (simulate_fmu): at each communication point t_k
fmpy sets the inputs interpolated at t_k, calls doStep(t_k, h) and records the
row of t_{k+1}.  So row k >= 1 of the result holds the inputs of t_{k-1} (the
recorded input columns show exactly those) and the outputs computed from them:
the outputs are direct feedthrough of the inputs the FMU currently holds, which
lag the input *signal* by one communication step.  Row 0 is read after
initialisation with the inputs of t_0.  test_sweep checks all three statements.
"""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from ctypes import byref

from fmpy import calloc, free
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy

from cvsa_reference import DEFAULTS, reference

INPUTS = ["rattle_extension", "rattle_velocity", "current", "force_request"]
OUTPUTS = ["force", "current_for_request", "power_dissipated", "current_applied"]


def assert_close(actual, expected, what, rtol=1e-9, atol=1e-9):
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    bad = ~np.isclose(actual, expected, rtol=rtol, atol=atol)
    if bad.any():
        k = np.flatnonzero(bad)
        lines = [f"  [{j}] fmu={actual.flat[j]!r} python={expected.flat[j]!r}" for j in k[:10]]
        raise AssertionError(f"{what}: {bad.sum()} of {bad.size} samples differ (rtol {rtol}):\n" + "\n".join(lines))


# ----------------------------------------------------------------------------- low-level driver


class Slave:
    """A CvsaDamper instance driven through fmpy's FMU2Slave (fmi2 calls one by one)."""

    def __init__(self, fmu: Path, unzip_dir: Path, name="damper", logging_on=False):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=str(unzip_dir),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        # our own fmi2CallbackLogger collects the FMU's messages (fmpy's native proxy
        # formats the printf-style arguments before they reach Python)
        self.messages: list[tuple[int, str, str]] = []

        def log(_env, _instance, status, category, message):
            self.messages.append((status, (category or b"").decode(), (message or b"").decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(cb))
        self._callbacks, self._log = cb, log  # keep alive as long as the instance
        self.fmu.instantiate(callbacks=cb, loggingOn=logging_on)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0
        self.h = 1e-3

    def set(self, **values):
        names = list(values)
        self.fmu.setReal([self.vr[n] for n in names], [float(values[n]) for n in names])

    def get(self, *names):
        vals = self.fmu.getReal([self.vr[n] for n in names])
        return dict(zip(names, vals))

    def step(self):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=self.h)
        self.t += self.h

    def evaluate(self, **inputs):
        """Set inputs, take one step, read all outputs."""
        self.set(**inputs)
        self.step()
        return self.get(*OUTPUTS)

    def close(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


@pytest.fixture(scope="module")
def unzip_dir(cvsa_fmu, tmp_path_factory):
    d = Path(extract(str(cvsa_fmu), unzipdir=str(tmp_path_factory.mktemp("cvsa"))))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture
def slave(cvsa_fmu, unzip_dir):
    s = Slave(cvsa_fmu, unzip_dir)
    yield s
    s.close()


def test_model_description_variables(cvsa_fmu):
    md = read_model_description(str(cvsa_fmu), validate=True)
    by = {v.name: v for v in md.modelVariables}
    for n in INPUTS:
        assert by[n].causality == "input", n
    for n in OUTPUTS:
        assert by[n].causality == "output", n
    for n, val in DEFAULTS.items():
        assert by[n].causality == "parameter", n
        assert float(by[n].start) == val, f"{n} start {by[n].start} != {val}"
        expected = "fixed" if n in ("current_min", "current_max") else "tunable"
        assert by[n].variability == expected, n
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


# ----------------------------------------------------------------------------- sweep


def sweep_inputs(t):
    T = t[-1]
    return {
        "rattle_extension": 0.13 * np.sin(2 * np.pi * 1.5 * t),
        # triangle wave -1.5 .. +1.5 m/s (4 periods), passing v = 0 exactly at t = 0
        "rattle_velocity": 1.5 * (2 / np.pi) * np.arcsin(np.sin(2 * np.pi * 2.0 * t)),
        "current": 0.3 + (1.6 - 0.3) * t / T,
        "force_request": 4000.0 * np.sin(2 * np.pi * 3.3 * t + 0.3),
    }


def test_sweep(cvsa_fmu, results_dir):
    h, T = 1e-3, 2.0
    n = int(round(T / h))
    t = np.arange(n + 1) * h
    u = sweep_inputs(t)
    signal = np.zeros(n + 1, dtype=[("time", float)] + [(k, float) for k in INPUTS])
    signal["time"] = t
    for k in INPUTS:
        signal[k] = u[k]
    res = simulate_fmu(str(cvsa_fmu), start_time=0.0, stop_time=T, step_size=h, output_interval=h,
                       input=signal, start_values={k: float(u[k][0]) for k in INPUTS},
                       output=INPUTS + OUTPUTS, validate=True)
    assert len(res) == n + 1
    np.testing.assert_allclose(res["time"], t, rtol=0, atol=1e-12)

    # 1. the inputs the FMU held at row k >= 1 are the signal at t_{k-1}; row 0 has t_0
    for k in INPUTS:
        held = np.concatenate([u[k][:1], u[k][:-1]])
        assert_close(res[k], held, f"fmpy input timing of {k}", rtol=1e-12, atol=1e-12)

    # 2. every output sample equals the Python model of the inputs held in that row
    ref = reference(res["rattle_extension"], res["rattle_velocity"], res["current"], res["force_request"])
    for k in OUTPUTS:
        assert_close(res[k], ref[k], f"sweep output {k}")

    # 3. ... which is not the model of the signal at the row's own time (one-step lag)
    ref_now = reference(u["rattle_extension"], u["rattle_velocity"], u["current"], u["force_request"])
    assert not np.allclose(res["force"], ref_now["force"], rtol=1e-6)

    # the sweep covers what it should
    assert res["current"].min() == pytest.approx(0.3) and res["current"].max() > 1.59
    assert res["rattle_velocity"].min() < -1.49 and res["rattle_velocity"].max() > 1.49
    assert (res["rattle_extension"] > 0.1).any() and (res["rattle_extension"] < -0.1).any()
    assert np.all(res["power_dissipated"] >= 0.0)
    dissipative = res["force_request"] * res["rattle_velocity"] > 0
    assert dissipative.any() and (~dissipative).any()
    assert np.all(res["current_for_request"][~dissipative] == 0.3)
    # the sweep passes v = 0 exactly (rows 0 and 1) with a request of 4000 sin(0.3) N > 0
    at_rest = res["rattle_velocity"] == 0.0
    assert at_rest.sum() >= 2 and np.all(res["force_request"][at_rest] > 0)

    with open(results_dir / "cvsa_damper_sweep.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time"] + INPUTS + OUTPUTS + [f"{k}_python" for k in OUTPUTS])
        for j in range(n + 1):
            w.writerow([repr(float(res["time"][j]))] + [repr(float(res[k][j])) for k in INPUTS + OUTPUTS]
                       + [repr(float(ref[k][j])) for k in OUTPUTS])


# ----------------------------------------------------------------------------- published table

# VEHICLE_DATA.md section 3: (current, velocity) -> force, with the table's rounding
TABLE = [
    (0.30, 0.05, 225.0, 0.5), (0.30, 0.26, 604.0, 0.5), (0.30, 1.0, 1200.0, 5.0), (0.30, -1.0, -600.0, 5.0),
    (0.95, 0.05, 881.0, 0.5), (0.95, 0.26, 2180.0, 5.0), (0.95, 1.0, 3600.0, 5.0), (0.95, -1.0, -1800.0, 5.0),
    (1.60, 0.05, 1540.0, 5.0), (1.60, 0.26, 3750.0, 5.0), (1.60, 1.0, 6000.0, 5.0), (1.60, -1.0, -3000.0, 5.0),
]
SLOPE_AT_ZERO = [(0.30, 4800.0, 50.0), (0.95, 18900.0, 50.0), (1.60, 33000.0, 50.0)]


@pytest.mark.parametrize("i,v,force,tol", TABLE, ids=[f"{i}A_{v}mps" for i, v, _, _ in TABLE])
def test_vehicle_data_table(slave, i, v, force, tol):
    out = slave.evaluate(rattle_extension=0.0, rattle_velocity=v, current=i, force_request=0.0)
    assert abs(out["force"] - force) <= tol, f"F({i} A, {v} m/s) = {out['force']} N, table {force} N"
    assert_close(out["force"], reference(0.0, v, i, 0.0)["force"], "force")


@pytest.mark.parametrize("i,slope,tol", SLOPE_AT_ZERO)
def test_slope_at_zero_velocity(slave, i, slope, tol):
    # finite difference on the rebound side and the FMU's directional derivative
    dv = 1e-7
    f1 = slave.evaluate(rattle_extension=0.0, rattle_velocity=dv, current=i, force_request=0.0)["force"]
    f0 = slave.evaluate(rattle_extension=0.0, rattle_velocity=0.0, current=i, force_request=0.0)["force"]
    assert f0 == 0.0
    assert abs((f1 - f0) / dv - slope) <= tol
    assert slave.md.coSimulation.providesDirectionalDerivative, "CvsaDamper declares its derivatives"
    slave.set(rattle_velocity=0.05)
    slave.step()
    d = slave.fmu.getDirectionalDerivative([slave.vr["force"]], [slave.vr["rattle_velocity"]], [1.0])[0]
    u = (i - 0.3) / 1.3
    fk, ch = 400 + 2600 * u, 800 + 2200 * u
    expected = fk / 0.1 / math.cosh(0.05 / 0.1) ** 2 + ch
    assert d == pytest.approx(expected, rel=1e-6), "fmi2GetDirectionalDerivative(force, rattle_velocity)"


def test_saturation_and_end_stops(slave):
    for i, x, v in [(0.0, 0.0, 0.5), (0.1, 0.0, -0.5), (1.9, 0.0, 0.5), (2.0, 0.12, 0.0), (0.3, -0.15, 0.0),
                    (1.0, 0.25, -0.3), (1.0, -0.2, 0.3)]:
        out = slave.evaluate(rattle_extension=x, rattle_velocity=v, current=i, force_request=500.0)
        ref = reference(x, v, i, 500.0)
        for k in OUTPUTS:
            assert_close(out[k], ref[k], f"{k} at i={i} x={x} v={v}")
    assert slave.evaluate(current=2.0)["current_applied"] == 1.6
    assert slave.evaluate(current=0.0)["current_applied"] == 0.3


@pytest.mark.parametrize("v", [0.0, -0.0, 0.004, -0.004], ids=["zero", "minus_zero", "in_band", "minus_in_band"])
def test_inverse_at_and_near_rest(slave, v):
    """At rest (v = 0) the damper dissipates nothing whatever the request: the specification's
    clipped inverse (F_req v > 0, else i_min) gives i_min = 0.3 A for any request. Inside the
    regularisation band (|v| < v_eps = 0.01 m/s) the inverse is evaluated at v_reg = +-v_eps:
    u = (F_req/s - 400 tanh(v_reg/0.1) - 800 v_reg) / (2600 tanh(v_reg/0.1) + 2200 v_reg),
    s = 1 in rebound, kappa_c = 0.5 in compression (the default map)."""
    for f_req in (1500.0, -1500.0):
        out = slave.evaluate(rattle_extension=0.0, rattle_velocity=v, current=1.0, force_request=f_req)
        expected = 0.3
        if f_req * v > 0.0:
            s = 1.0 if v > 0 else 0.5
            v_reg = math.copysign(0.01, v)
            th = math.tanh(v_reg / 0.1)
            u = (f_req / s - 400.0 * th - 800.0 * v_reg) / (2600.0 * th + 2200.0 * v_reg)
            expected = 0.3 + 1.3 * min(max(u, 0.0), 1.0)
        assert out["current_for_request"] == pytest.approx(expected, rel=1e-12), (v, f_req)


def test_direct_feedthrough(slave):
    """The outputs depend 'dependent'ly on the inputs (ModelStructure): after fmi2SetReal
    on an input, fmi2GetReal returns outputs of the new input without a doStep."""
    slave.evaluate(rattle_extension=0.0, rattle_velocity=0.2, current=1.0, force_request=1000.0)
    slave.set(rattle_velocity=-0.4, current=1.2, force_request=-800.0, rattle_extension=0.11)
    out = slave.get(*OUTPUTS)
    ref = reference(0.11, -0.4, 1.2, -800.0)
    for k in OUTPUTS:
        assert_close(out[k], ref[k], f"{k} read right after fmi2SetReal (no doStep)")


# ----------------------------------------------------------------------------- parameters


CHANGED = {"knee_force_soft": 350.0, "knee_force_hard": 3500.0, "slope_soft": 900.0, "slope_hard": 2500.0,
           "knee_velocity": 0.08, "compression_ratio": 0.7, "velocity_regularisation": 0.02,
           "stroke_rebound": 0.05, "stroke_compression": 0.08, "end_stop_stiffness": 1.0e6}


def test_changed_parameters_via_start_values(cvsa_fmu):
    h, T = 1e-3, 0.5
    n = int(round(T / h))
    t = np.arange(n + 1) * h
    u = sweep_inputs(t)
    signal = np.zeros(n + 1, dtype=[("time", float)] + [(k, float) for k in INPUTS])
    signal["time"] = t
    for k in INPUTS:
        signal[k] = u[k]
    res = simulate_fmu(str(cvsa_fmu), start_time=0.0, stop_time=T, step_size=h, output_interval=h,
                       input=signal, start_values=dict(CHANGED), output=INPUTS + OUTPUTS, validate=True)
    ref = reference(res["rattle_extension"], res["rattle_velocity"], res["current"], res["force_request"], CHANGED)
    for k in OUTPUTS:
        assert_close(res[k], ref[k], f"{k} with changed parameters")
    default = reference(res["rattle_extension"], res["rattle_velocity"], res["current"], res["force_request"])
    assert not np.allclose(res["force"], default["force"], rtol=1e-3)


def test_tunable_parameter_during_simulation(slave):
    before = slave.evaluate(rattle_extension=0.0, rattle_velocity=0.3, current=0.8, force_request=0.0)
    slave.set(knee_force_hard=4000.0, compression_ratio=0.8)
    after = slave.evaluate(rattle_velocity=-0.3)
    assert_close(before["force"], reference(0.0, 0.3, 0.8, 0.0)["force"], "force before tuning")
    p = {"knee_force_hard": 4000.0, "compression_ratio": 0.8}
    assert_close(after["force"], reference(0.0, -0.3, 0.8, 0.0, p)["force"], "force after tuning")


# ----------------------------------------------------------------------------- invalid inputs


@pytest.mark.parametrize("bad", [float("nan"), 2.5, -0.1, float("inf")], ids=["nan", "above_max", "below_min", "inf"])
def test_invalid_current_is_an_error(cvsa_fmu, unzip_dir, bad):
    slave = Slave(cvsa_fmu, unzip_dir, "invalid", logging_on=True)
    try:
        _check_invalid_current(slave, bad)
    finally:
        slave.close()


def _check_invalid_current(slave, bad):
    good = slave.evaluate(rattle_extension=0.0, rattle_velocity=0.4, current=1.1, force_request=0.0)
    slave.messages.clear()
    with pytest.raises(FMICallException) as exc:
        slave.set(current=bad)
    assert "fmi2SetReal" in str(exc.value) and exc.value.status >= 3, str(exc.value)
    errors = [m for m in slave.messages if m[0] >= 3]
    assert errors and any("current" in m[2] for m in errors), f"no fmi2Error message naming 'current': {slave.messages}"
    # the rejected value was not taken, and the instance still steps and answers
    slave.step()
    out = slave.get("current", *OUTPUTS)
    assert out["current"] == 1.1
    assert_close(out["force"], good["force"], "force after the rejected fmi2SetReal")
    out = slave.evaluate(current=0.5, rattle_velocity=-0.2)
    assert_close(out["force"], reference(0.0, -0.2, 0.5, 0.0)["force"], "force after recovery")


# ----------------------------------------------------------------------------- FMU state


def _run(slave, schedule):
    rows = []
    for vals in schedule:
        rows.append(slave.evaluate(**vals))
    return [[r[k] for k in OUTPUTS] for r in rows]


def _schedule(n, seed):
    rng = np.random.default_rng(seed)
    return [dict(rattle_extension=float(rng.uniform(-0.15, 0.15)), rattle_velocity=float(rng.uniform(-1.5, 1.5)),
                 current=float(rng.uniform(0.2, 1.7)), force_request=float(rng.uniform(-3000, 3000)))
            for _ in range(n)]


def test_fmu_state_round_trip(slave):
    _run(slave, _schedule(20, 1))
    slave.set(knee_force_soft=420.0)
    t_saved = slave.t
    at_save = slave.get(*INPUTS, *OUTPUTS)
    state = slave.fmu.getFMUstate()
    continuation = _schedule(30, 2)
    first = _run(slave, continuation)

    # change inputs and a parameter, then go back
    slave.set(knee_force_soft=999.0, current=1.5, rattle_velocity=-1.0)
    slave.fmu.setFMUstate(state)
    slave.t = t_saved
    assert slave.get(*INPUTS, *OUTPUTS) == at_save, "values right after fmi2SetFMUstate"
    assert _run(slave, continuation) == first, "continuation after fmi2SetFMUstate"

    # serialise, de-serialise into a new state object, restore from it
    blob = slave.fmu.serializeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 0
    slave.fmu.freeFMUstate(state)
    restored = slave.fmu.deSerializeFMUstate(blob)
    slave.set(knee_force_soft=111.0)
    slave.fmu.setFMUstate(restored)
    slave.t = t_saved
    assert slave.get(*INPUTS, *OUTPUTS) == at_save, "values after de-serialised state"
    assert _run(slave, continuation) == first, "continuation after de-serialised state"
    slave.fmu.freeFMUstate(restored)


def test_state_in_second_instance(cvsa_fmu, unzip_dir):
    """A serialised state restores into another instance of the same FMU."""
    a, b = Slave(cvsa_fmu, unzip_dir, "a"), Slave(cvsa_fmu, unzip_dir, "b")
    try:
        _run(a, _schedule(10, 3))
        a.set(slope_hard=3300.0)
        blob = a.fmu.serializeFMUstate(sa := a.fmu.getFMUstate())
        a.fmu.freeFMUstate(sa)
        sb = b.fmu.deSerializeFMUstate(blob)
        b.fmu.setFMUstate(sb)
        b.fmu.freeFMUstate(sb)
        b.t = a.t
        sched = _schedule(10, 4)
        assert _run(a, sched) == _run(b, sched)
    finally:
        a.close()
        b.close()


# ----------------------------------------------------------------------------- plot


def test_force_velocity_map_plot(slave, results_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    v = np.linspace(-1.5, 1.5, 301)
    fig, ax = plt.subplots(figsize=(7, 5))
    for i in (0.3, 0.625, 0.95, 1.275, 1.6):
        f = np.array([slave.evaluate(rattle_extension=0.0, rattle_velocity=float(x), current=i,
                                     force_request=0.0)["force"] for x in v])
        assert_close(f, reference(0.0, v, i, 0.0)["force"], f"map at {i} A")
        ax.plot(v, f / 1000.0, label=f"{i:.3g} A (FMU)")
        ax.plot(v[::15], reference(0.0, v[::15], i, 0.0)["force"] / 1000.0, "k.", ms=3)
    ax.set_xlabel("rattle velocity [m/s] (positive = rebound)")
    ax.set_ylabel("damper force [kN]")
    ax.set_title("CvsaDamper force map (dots: Python reference)")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    out = results_dir / "cvsa_damper_map.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    assert out.stat().st_size > 10_000
