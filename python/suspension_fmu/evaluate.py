"""One evaluation of a design with fmpy, the same calling sequence and arithmetic as the
Rust worker (host/src/optimize/worker.rs): fmi2Reset between designs, the start values, the
design, the inputs of each communication point held over the step, and the measures
accumulated sample by sample in the same order, so that the results are the same numbers.
"""
from __future__ import annotations

import hashlib
import math
import os
import tempfile
import time

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

# One runner per worker process and FMU (keyed by the archive's SHA-256).
_RUNNERS: dict[str, "Runner"] = {}


class Accumulator:
    """A running aggregate (host/src/optimize/problem/measure.rs, sample for sample)."""

    def __init__(self, aggregate: str):
        self.aggregate = aggregate
        self.sum = 0.0
        self.squares = 0.0
        self.count = 0
        self.value = {"max": -math.inf, "max_abs": -math.inf, "min": math.inf}.get(aggregate, math.nan)

    def push(self, v: float) -> None:
        self.count += 1
        a = self.aggregate
        if a == "final":
            self.value = v
        elif a == "rms":
            self.sum += v * v
        elif a == "mean":
            self.sum += v
        elif a == "std":
            self.sum += v
            self.squares += v * v
        elif a == "max":
            self.value = v if (v > self.value or math.isnan(v)) else self.value
        elif a == "min":
            self.value = v if (v < self.value or math.isnan(v)) else self.value
        elif a == "max_abs":
            w = abs(v)
            self.value = w if (w > self.value or math.isnan(w)) else self.value
        else:
            raise ValueError(f"unknown aggregate {a}")

    def result(self) -> float:
        if self.count == 0:
            return math.nan
        a, n = self.aggregate, float(self.count)
        if a == "rms":
            return math.sqrt(self.sum / n)
        if a == "mean":
            return self.sum / n
        if a == "std":
            mean = self.sum / n
            variance = self.squares / n - mean * mean
            return 0.0 if variance < 0.0 else math.sqrt(variance)
        return self.value


class Runner:
    """An FMU extracted once and one instance reused between designs."""

    def __init__(self, path: str):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName="campaign")
        self.slave.instantiate()
        self.used = False

    def renew(self) -> None:
        """A new instance after an unexpected error (the old one may be unusable)."""
        try:
            self.slave.freeInstance()
        except Exception:
            pass
        self.slave.instantiate()
        self.used = False

    def set(self, var: dict, value: float) -> None:
        vr, kind = [var["vr"]], var["type"]
        if kind == "Real":
            self.slave.setReal(vr, [value])
        elif kind in ("Integer", "Enumeration"):
            self.slave.setInteger(vr, [int(round(value))])
        elif kind == "Boolean":
            self.slave.setBoolean(vr, [value != 0.0])
        else:
            raise ValueError(f"{var['name']} is a String")

    def get(self, variables: list[dict], reals: list[int]) -> list[float]:
        real_values = iter(self.slave.getReal(reals)) if reals else iter(())
        out = []
        for var in variables:
            kind = var["type"]
            if kind == "Real":
                out.append(float(next(real_values)))
            elif kind in ("Integer", "Enumeration"):
                out.append(float(self.slave.getInteger([var["vr"]])[0]))
            elif kind == "Boolean":
                out.append(1.0 if self.slave.getBoolean([var["vr"]])[0] else 0.0)
            else:
                out.append(math.nan)
        return out

    def run(self, setup: dict, case: dict, rows: list[list[float]]) -> dict:
        started = time.perf_counter()
        measures = [m["var"] for m in setup["measures"]]
        try:
            values = self._run(setup, case, rows, measures, started)
        except FMICallException as e:
            status = "discarded" if getattr(e, "status", None) == 2 else "failed"
            return _outcome(len(measures), status, f"{e}", started)
        except _Timeout as e:
            return _outcome(len(measures), "timeout", str(e), started)
        except Exception as e:  # a design never stops the campaign
            self.renew()
            return _outcome(len(measures), "failed", f"{type(e).__name__}: {e}", started)
        bad = next((k for k, v in enumerate(values) if not math.isfinite(v)), None)
        if bad is not None:
            out = _outcome(len(measures), "failed", f"measure {bad + 1} of `{measures[bad]['name']}` is {values[bad]}", started)
            out["measures"] = [_json(v) for v in values]
            return out
        return {"measures": values, "status": "ok", "message": "", "wall": time.perf_counter() - started}

    def _run(self, setup, case, rows, measures, started):
        s = self.slave
        if self.used:
            s.reset()
        self.used = True
        s.setupExperiment(startTime=setup["start"], stopTime=setup["stop"])
        for fixed in setup["fixed"]:
            self.set(fixed["var"], fixed["value"])
        for var, value in zip(setup["design"], case["design"]):
            self.set(var, value)
        target = setup["seed_target"]
        if case["seed"] is not None and isinstance(target, dict):
            self.set(target["parameter"], case["seed"])
        inputs = setup["inputs"]

        def apply(k):
            for var, value in zip(inputs, rows[k]):
                self.set(var, value)

        s.enterInitializationMode()
        apply(0)
        s.exitInitializationMode()
        times = setup["times"]
        last = len(times) - 1
        window = setup["window_start"] - 1e-9 * setup["step"]
        reals = [v["vr"] for v in measures if v["type"] == "Real"]
        accumulators = [Accumulator(m["aggregate"]) for m in setup["measures"]]
        aggregates = [m["aggregate"] for m in setup["measures"]]

        def sample(k):
            t = times[k]
            for acc, aggregate, v in zip(accumulators, aggregates, self.get(measures, reals)):
                if t >= window or (k == last and aggregate == "final"):
                    acc.push(v)

        sample(0)
        limit = setup["time_limit"]
        for k in range(last):
            if k > 0:
                apply(k)
            t, nxt = times[k], times[k + 1]
            s.doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t)
            sample(k + 1)
            if k % 64 == 0 and time.perf_counter() - started > limit:
                raise _Timeout(f"over the time limit of {limit} s at t = {nxt}")
        s.terminate()
        return [a.result() for a in accumulators]


class _Timeout(Exception):
    pass


def _json(v: float):
    return v if math.isfinite(v) else None


def _outcome(count: int, status: str, message: str, started: float) -> dict:
    return {"measures": [None] * count, "status": status, "message": message,
            "wall": time.perf_counter() - started}


def runner_for(fmu_bytes: bytes) -> Runner:
    """The worker process's runner of this FMU (written to a private file once)."""
    key = hashlib.sha256(fmu_bytes).hexdigest()
    runner = _RUNNERS.get(key)
    if runner is None:
        directory = tempfile.mkdtemp(prefix="sfmu-campaign-")
        path = os.path.join(directory, "model.fmu")
        with open(path, "wb") as f:
            f.write(fmu_bytes)
        runner = Runner(path)
        _RUNNERS[key] = runner
    return runner


def evaluate_case(fmu_bytes: bytes, setup: dict, case: dict, rows: list[list[float]]) -> dict:
    """The Dask task: one case on this worker's runner."""
    return runner_for(fmu_bytes).run(setup, case, rows)
