"""A fixed-step co-simulation master in Python over fmpy's ``FMU2Slave``, for SSP files.

The system is read by fmpy's own SSP reader (``fmpy.ssp.ssd.read_ssd``, which validates
``SystemStructure.ssd`` and every ``.ssv`` it references against the SSP 1.0 schema), so this
is an implementation independent of the Rust one, following the calling sequence that
``docs/system_format.md`` documents for the Rust master:

* parameters after ``fmi2SetupExperiment``, then Initialization Mode, where the outputs are
  read and the inputs set from them in n - 1 further passes for n components;
* Jacobi: every input from the outputs of t_k, every component steps, every output read;
* Gauss-Seidel: component by component in the SSD's order: set, step, read;
* communication points t_0 + k h, the last one exactly the stop time.

One value per fmi2SetReal/fmi2GetReal call (the Rust master groups them).
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from pathlib import Path
from typing import Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import read_ssd

import hosts


def _set_parameter(fmu: FMU2Slave, vr: int, kind: str, text: str) -> None:
    if kind == "Real":
        fmu.setReal([vr], [float(text)])
    elif kind == "Integer":
        fmu.setInteger([vr], [int(text)])
    elif kind == "Boolean":
        fmu.setBoolean([vr], [text in ("true", "1")])
    else:
        raise ValueError(f"{kind} parameters are not used by these tests")


def communication_points(start: float, stop: float, step: float) -> list[float]:
    n = int(np.ceil((stop - start) / step - 1e-9))
    return [start + k * step for k in range(n)] + [stop]


def run(ssp: Path, step: float, stop: float, algorithm: str, record: Sequence[str],
        start: float = 0.0) -> dict[str, np.ndarray]:
    """Runs the SSP; returns ``{"time": ..., "component.variable": ...}`` for every recorded
    variable, one row per communication point."""
    assert algorithm in ("jacobi", "gauss-seidel")
    ssd = read_ssd(str(ssp), validate=True)
    components = [e for e in ssd.system.elements]
    work = Path(tempfile.mkdtemp(prefix="cosim-loop-"))
    slaves, variables, unzipped = [], [], []
    try:
        with zipfile.ZipFile(ssp) as zf:
            zf.extractall(work)
        for c in components:
            path = work / c.source
            md = read_model_description(str(path))
            unzipped.append(extract(str(path)))
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped[-1],
                            modelIdentifier=md.coSimulation.modelIdentifier, instanceName=c.name)
            fmu.instantiate()
            fmu.setupExperiment(startTime=start, stopTime=stop)
            vars_ = {v.name: v for v in md.modelVariables}
            for binding in c.parameterBindings:
                for parameter_set in binding.parameterValues:
                    for p in parameter_set.parameters:
                        _set_parameter(fmu, vars_[p.name].valueReference, p.type, p.value)
            slaves.append(fmu)
            variables.append(vars_)
        index = {c.name: i for i, c in enumerate(components)}

        def split(full: str) -> tuple[int, str]:
            comp, var = full.split(".", 1)
            return index[comp], var

        connections = [(f"{k.startElement}.{k.startConnector}", f"{k.endElement}.{k.endConnector}")
                       for k in ssd.system.connections]
        reads = {u: [] for u in range(len(components))}
        for full in [a for a, _ in connections] + list(record):
            u, var = split(full)
            if full not in reads[u]:
                reads[u].append(full)
        latest: dict[str, float] = {}

        def read(u: int) -> None:
            for full in reads[u]:
                latest[full] = slaves[u].getReal([variables[u][split(full)[1]].valueReference])[0]

        def write(u: int) -> None:
            for source, target in connections:
                v, var = split(target)
                if v == u:
                    slaves[u].setReal([variables[u][var].valueReference], [latest[source]])

        def exchange(between) -> None:
            n = len(slaves)
            if algorithm == "jacobi":
                for u in range(n):
                    write(u)
                for u in range(n):
                    between(u)
                for u in range(n):
                    read(u)
            else:
                for u in range(n):
                    write(u)
                    between(u)
                    read(u)

        for fmu in slaves:
            fmu.enterInitializationMode()
        for u in range(len(slaves)):
            read(u)
        for _ in range(len(slaves) - 1):
            exchange(lambda u: None)
        for fmu in slaves:
            fmu.exitInitializationMode()
        for u in range(len(slaves)):
            read(u)
        points = communication_points(start, stop, step)
        rows = [[points[0]] + [latest[r] for r in record]]
        for t, nxt in zip(points[:-1], points[1:]):
            exchange(lambda u: slaves[u].doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t))
            rows.append([nxt] + [latest[r] for r in record])
        for fmu in slaves:
            fmu.terminate()
            fmu.freeInstance()
    finally:
        shutil.rmtree(work, ignore_errors=True)
        for d in unzipped:
            shutil.rmtree(d, ignore_errors=True)
    return hosts.columns(rows, record)
