"""fmi2GetFMUstate + fmi2SetFMUstate per pair through ctypes (fmpy's FMU2Slave), beyond the
cost of two trivial calls, for one or more FMUs in one process.

    .venv/bin/python bench/fmu_state_pair.py fmu/DoubleWishbone.fmu [OTHER.fmu ...] [--pairs N]

Each FMU is initialised and stepped 0.5 s on a 2 cm, 1.5 Hz road (its first Real input, if
any), then N pairs run on one reused state handle (the host's usual pattern: the state is
overwritten in place), timed against N pairs of trivial calls (two fmi2GetReal of one value);
the best of five rounds is reported.
"""

from __future__ import annotations

import argparse
import ctypes
import math
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2FMUstate, fmi2Real, fmi2ValueReference


def measure(path: str, pairs: int) -> tuple[float, float]:
    md = read_model_description(path)
    unzipdir = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="bench")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    output = next(v for v in md.modelVariables if v.causality == "output" and v.type == "Real")
    h = 1e-3
    for k in range(500):
        if inputs:
            fmu.setReal([inputs[0].valueReference], [0.02 * math.sin(2 * math.pi * 1.5 * k * h)])
        fmu.doStep(k * h, h)
    state = fmi2FMUstate()
    fmu.fmi2GetFMUstate(fmu.component, ctypes.byref(state))
    vr = (fmi2ValueReference * 1)(output.valueReference)
    value = (fmi2Real * 1)()

    def pair_loop() -> float:
        t0 = time.perf_counter()
        for _ in range(pairs):
            fmu.fmi2GetFMUstate(fmu.component, ctypes.byref(state))
            fmu.fmi2SetFMUstate(fmu.component, state)
        return time.perf_counter() - t0

    def trivial_loop() -> float:
        t0 = time.perf_counter()
        for _ in range(pairs):
            fmu.fmi2GetReal(fmu.component, vr, 1, value)
            fmu.fmi2GetReal(fmu.component, vr, 1, value)
        return time.perf_counter() - t0

    best_pair, best_trivial = math.inf, math.inf
    for _ in range(5):
        best_pair = min(best_pair, pair_loop())
        best_trivial = min(best_trivial, trivial_loop())
    fmu.fmi2FreeFMUstate(fmu.component, ctypes.byref(state))
    fmu.terminate()
    fmu.freeInstance()
    return best_pair / pairs * 1e6, best_trivial / pairs * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("fmus", nargs="+")
    parser.add_argument("--pairs", type=int, default=20000)
    args = parser.parse_args()
    print(f"{'FMU':<40} {'get+set [us]':>13} {'2 trivial [us]':>15} {'beyond [us]':>12}")
    for path in args.fmus:
        pair, trivial = measure(path, args.pairs)
        print(f"{path:<40} {pair:13.2f} {trivial:15.2f} {pair - trivial:12.2f}")


if __name__ == "__main__":
    main()
