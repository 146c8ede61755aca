"""The SSP hosts the tests load this project's .ssp files in, and the Rust master's command line.

Every runner returns ``{"time": t, "component.variable": values, ...}`` with one row per
communication point (row 0 after initialization), like hosts.py does for single FMUs.

* libcosim: ``CosimExecution.from_ssp_file`` (its SSP loader applies each component's first
  parameter set and takes the step from the SSD's fixed-step annotation); a time-series
  observer records.
* ecos: ``EcosSimulation(ssp_path=...)``, ``init(parameter_set=...)`` applies the named set;
  ``get_real`` after every step.
* Rust: ``suspension-fmu cosim`` writes a CSV.
"""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

import hosts


def cli(repo_root: Path) -> Path:
    binary = repo_root / "target" / "release" / "suspension-fmu"
    assert binary.is_file(), f"{binary} missing: ./test.sh builds it with `cargo run --release -- pack`"
    return binary


def pack(repo_root: Path, description: Path, fmu_dir: Path, out: Path) -> Path:
    done = subprocess.run([str(cli(repo_root)), "ssp", str(description), "--fmu-dir", str(fmu_dir),
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out


def run_rust(repo_root: Path, ssp: Path, step: float, stop: float, algorithm: str,
             record: Sequence[str], out: Path) -> dict[str, np.ndarray]:
    args = [str(cli(repo_root)), "cosim", str(ssp), "--step", repr(step), "--stop-time", repr(stop),
            "--algorithm", algorithm, "--out", str(out)]
    for r in record:
        args += ["--record", r]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    table = pd.read_csv(out)
    return {name: table[name].to_numpy() for name in ["time", *record]}


def run_libcosim(ssp: Path, steps: int, record: Sequence[str]) -> dict[str, np.ndarray]:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp))
    slaves = {s.name.decode(): s.index for s in execution.slave_infos()}

    def reference(component: str, variable: str) -> int:
        found = [v.reference for v in execution.slave_variables(slaves[component]) if v.name.decode() == variable]
        assert found, f"libcosim has no {component}.{variable}"
        return found[0]

    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    assert execution.add_observer(observer)
    targets = [(slaves[c], reference(c, v)) for c, v in (r.split(".", 1) for r in record)]
    for index, vr in targets:
        assert observer.start_time_series(index, vr, CosimVariableType.REAL)
    assert execution.step(steps), "libcosim could not step the system"
    out: dict[str, np.ndarray] = {}
    for name, (index, vr) in zip(record, targets):
        # As in hosts.run_libcosim: step 0 and steps 1..n read apart (libcosimpy 0.0.6 trims
        # buffers at samples of step number 0).
        _, _, v0 = observer.time_series_real_samples(index, vr, from_step=0, sample_count=2)
        t1, s1, v1 = observer.time_series_real_samples(index, vr, from_step=1, sample_count=steps)
        assert list(s1) == list(range(1, steps + 1)), f"libcosim steps {list(s1)[:5]}..."
        out["time"] = np.array([0.0] + [t * 1e-9 for t in t1])
        out[name] = np.array([v0[0], *v1], dtype=float)
    return out


def run_ecos(ssp: Path, step: float, steps: int, parameter_set: str,
             record: Sequence[str]) -> dict[str, np.ndarray]:
    hosts.ensure_tbb()
    from ecospy import EcosLib, EcosSimulation

    EcosLib.set_log_level("warn")
    names = [r.replace(".", "::", 1) for r in record]
    sim = EcosSimulation(ssp_path=str(ssp), step_size=step)
    try:
        assert sim.init(0.0, parameter_set), f"ecos init failed: {EcosLib.get_last_error()}"
        rows = [[sim.get_time()] + [sim.get_real(n) for n in names]]
        for _ in range(steps):
            sim.step(1)
            rows.append([sim.get_time()] + [sim.get_real(n) for n in names])
        sim.terminate()
    finally:
        sim.free()
    return hosts.columns(rows, record)


def ecos_value(ssp: Path, step: float, parameter_set: str, getter: str, name: str):
    """One variable of any type right after ecos initialized the system."""
    hosts.ensure_tbb()
    from ecospy import EcosSimulation

    sim = EcosSimulation(ssp_path=str(ssp), step_size=step)
    try:
        assert sim.init(0.0, parameter_set)
        return getattr(sim, getter)(name.replace(".", "::", 1))
    finally:
        sim.terminate()
        sim.free()
