"""Drivers for the FMI host programs the tests run our FMUs in.

Every driver runs the same fixed-step co-simulation and returns the samples in
one layout: a dict ``{"time": t, name: values, ...}`` of numpy arrays with
``n_steps + 1`` rows, where row 0 is read right after initialisation (t_0) and
row k (k >= 1) is read after the k-th ``fmi2DoStep`` (t_k = t_0 + k*h).

Inputs are given per step: ``inputs[name][k]`` is the value the host sets at the
communication point t_k, before the doStep from t_k to t_{k+1}; row 0 uses
``inputs[name][0]`` too (it is also passed as the start value).  So for a
direct-feedthrough FMU, row k >= 1 holds f(inputs[k-1]) and row 0 holds
f(inputs[0]).  This is what all three hosts do (checked in
test_fmi_hosts.py):

* fmpy (``simulate_fmu``, CS): ``Input.apply(t_k)`` then ``doStep(t_k, h)``,
  then the Recorder samples at t_{k+1}.
* libcosim: an override manipulator value set before ``execution.step()`` is
  applied with fmi2SetReal at t_k before doStep; the time-series observer
  stores the values read after the step under step number k+1 / time t_{k+1}.
* ecos: ``set_real`` before ``step()``, ``get_real`` after it.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from fmpy import read_model_description, simulate_fmu


def variables(fmu: Path) -> dict:
    md = read_model_description(str(fmu))
    return {v.name: v for v in md.modelVariables}


def default_step(fmu: Path) -> tuple[float, float, float]:
    """(start, stop, step) of the FMU's DefaultExperiment (fallbacks: 0, 1, 1e-3)."""
    md = read_model_description(str(fmu))
    de = md.defaultExperiment
    start = float(de.startTime) if de is not None and de.startTime is not None else 0.0
    stop = float(de.stopTime) if de is not None and de.stopTime is not None else 1.0
    step = float(de.stepSize) if de is not None and de.stepSize is not None else 1e-3
    return start, stop, step


def _input_names(inputs: Mapping[str, Sequence[float]] | None) -> list[str]:
    return list(inputs) if inputs else []


def run_fmpy(
    fmu: Path,
    step: float,
    n_steps: int,
    outputs: Sequence[str],
    start_values: Mapping[str, float] | None = None,
    inputs: Mapping[str, Sequence[float]] | None = None,
    start_time: float = 0.0,
) -> dict[str, np.ndarray]:
    start_values = dict(start_values or {})
    input_signal = None
    if inputs:
        t_in = start_time + np.arange(n_steps + 1) * step
        dtype = [("time", np.float64)] + [(n, np.float64) for n in inputs]
        input_signal = np.zeros(n_steps + 1, dtype=dtype)
        input_signal["time"] = t_in
        for n, vals in inputs.items():
            input_signal[n] = np.asarray(vals, dtype=float)[: n_steps + 1]
            start_values.setdefault(n, float(vals[0]))
    res = simulate_fmu(
        str(fmu),
        start_time=start_time,
        stop_time=start_time + n_steps * step,
        step_size=step,
        output_interval=step,
        start_values=start_values,
        input=input_signal,
        output=list(outputs),
        fmi_type="CoSimulation",
        validate=True,
    )
    out = {"time": np.asarray(res["time"], dtype=float)}
    for n in outputs:
        out[n] = np.asarray(res[n], dtype=float)
    return out


def run_libcosim(
    fmu: Path,
    step: float,
    n_steps: int,
    outputs: Sequence[str],
    start_values: Mapping[str, float] | None = None,
    inputs: Mapping[str, Sequence[float]] | None = None,
    start_time: float = 0.0,
) -> dict[str, np.ndarray]:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    assert start_time == 0.0, "libcosim executions created from a step size start at t = 0"
    log_output_level(CosimLogLevel.WARNING)
    mv = variables(fmu)
    step_ns = int(round(step * 1e9))
    assert abs(step_ns * 1e-9 - step) < 1e-15, "step must be a whole number of nanoseconds"

    execution = CosimExecution.from_step_size(step_size=step_ns)
    slave = CosimLocalSlave(fmu_path=str(fmu), instance_name="fmu")
    idx = execution.add_local_slave(local_slave=slave)
    assert idx >= 0, f"libcosim could not load {fmu}"

    sv = dict(start_values or {})
    for n, vals in (inputs or {}).items():
        sv.setdefault(n, float(vals[0]))
    for n, val in sv.items():
        assert execution.real_initial_value(idx, mv[n].valueReference, float(val)), f"real_initial_value({n})"

    observer = CosimObserver.create_time_series(buffer_size=n_steps + 10)
    assert execution.add_observer(observer)
    for n in outputs:
        assert observer.start_time_series(idx, mv[n].valueReference, CosimVariableType.REAL)
    manipulator = CosimManipulator.create_override()
    assert execution.add_manipulator(manipulator)

    for k in range(n_steps):
        for n in _input_names(inputs):
            assert manipulator.slave_real_values(idx, [mv[n].valueReference], [float(inputs[n][k])])
        assert execution.step(1), f"libcosim step {k} failed"

    out: dict[str, np.ndarray] = {}
    for n in outputs:
        vr = mv[n].valueReference
        # libcosimpy 0.0.6 trims its result buffers by counting step numbers equal
        # to 0, which also drops a genuine step-0 sample (and the last one with
        # it); so read step 0 and steps 1..n separately, each with an exact count.
        t0, s0, v0 = observer.time_series_real_samples(idx, vr, from_step=0, sample_count=2)
        t1, s1, v1 = observer.time_series_real_samples(idx, vr, from_step=1, sample_count=n_steps)
        assert len(s1) == n_steps and list(s1) == list(range(1, n_steps + 1)), f"libcosim steps: {s1[:5]}..."
        out["time"] = np.array([0.0] + [t * 1e-9 for t in t1])
        out[n] = np.array([v0[0]] + list(v1), dtype=float)
    return out


def ensure_tbb() -> None:
    """ecos needs libtbb.so.12 (Debian package libtbb12, installed by test.sh)."""
    try:
        ctypes.CDLL("libtbb.so.12")
    except OSError as e:  # pragma: no cover - environment problem
        raise RuntimeError("ecospy needs libtbb.so.12: apt-get install libtbb12") from e


def run_ecos(
    fmu: Path,
    step: float,
    n_steps: int,
    outputs: Sequence[str],
    start_values: Mapping[str, float] | None = None,
    inputs: Mapping[str, Sequence[float]] | None = None,
    start_time: float = 0.0,
) -> dict[str, np.ndarray]:
    ensure_tbb()
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure

    EcosLib.set_log_level("warn")
    inst = "fmu"
    sv = dict(start_values or {})
    for n, vals in (inputs or {}).items():
        sv.setdefault(n, float(vals[0]))
    ss = EcosSimulationStructure()
    ss.add_model(inst, os.fspath(fmu))
    params = {f"{inst}::{n}": float(v) for n, v in sv.items()}
    if params:
        ss.add_parameter_set("start", params)
    sim = EcosSimulation(structure=ss, step_size=step)
    try:
        ok = sim.init(start_time, "start" if params else None)
        assert ok, f"ecos init failed: {EcosLib.get_last_error()}"
        rows = [[sim.get_time()] + [sim.get_real(f"{inst}::{n}") for n in outputs]]
        for k in range(n_steps):
            for n in _input_names(inputs):
                sim.set_real(f"{inst}::{n}", float(inputs[n][k]))
            sim.step(1)
            rows.append([sim.get_time()] + [sim.get_real(f"{inst}::{n}") for n in outputs])
        sim.terminate()
    finally:
        sim.free()
        ss.free()
    return columns(rows, outputs)


def columns(rows: Sequence[Sequence[float]], names: Sequence[str]) -> dict[str, np.ndarray]:
    """Rows of ``[time, value per name]`` as ``{"time": ..., name: ...}``."""
    a = np.array(rows, dtype=float)
    out = {"time": a[:, 0]}
    for j, n in enumerate(names):
        out[n] = a[:, j + 1]
    return out


HOSTS = {"fmpy": run_fmpy, "libcosim": run_libcosim, "ecos": run_ecos}
