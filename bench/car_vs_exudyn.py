#!/usr/bin/env python3
"""Side by side in one process: the full car as our FMUs and as the Exudyn model (issue 10).

12 s of the embedded road (the filtered white noise of "Optimization of mechatronic systems:
application to a modern car equipped with a semi-active suspension", 4.2 cm peak):

* our FMUs in this Python process through fmpy's FMU2Slave (instantiate, initialise, one
  fmi2DoStep per 1 ms communication step; each doStep timed, wall and CPU, outputs read
  outside the timed call):
  - SemiActiveCar, the closed loop: map dampers (damper_model 1) and the standard controller
    (the defaults), the same with internal steps of 0.5 ms (max_step), and with the hydraulic
    dampers (damper_model 2);
  - CarPlant passive with linear dampers (damper_model 0): the like-for-like model of Exudyn's;
* the Exudyn model of ``python/exudyn_reference/full_car.py`` (the one the item-8 test
  compares; linear dampers), generalised-alpha at the steps ``--steps`` with Exudyn's default
  Newton settings (modified Newton, 1e-8 / 1e-10) and each linear solver of ``--solvers``;
  its tyre user functions read the generator's exact road (FourPosterRoad sampled at 1/8 ms,
  cubic Hermite), the road the car FMUs evaluate at every RK stage. Timed: SolveDynamic,
  wall and CPU. Full Newton (a Jacobian per iteration) and a Jacobian update per step cost
  7-11x more at the same accuracy, index-2 Newmark 1.6x: not run.

Accuracy, the largest RMS error of the body accelerations (heave, pitch, roll and the four
corner accelerations a_body_*) relative to their RMS:
* Exudyn and CarPlant against a converged reference: the Richardson extrapolation of Exudyn at
  ``--reference-step`` and half of it with Newton to 1e-10 on the same road (second order: the
  error quarters with each halving). CarPlant at max_step = 0.2 ms (the smallest it accepts)
  is shown against it too;
* SemiActiveCar (its map dampers and controller have no Exudyn counterpart) against itself with
  internal steps of 0.2 ms (max_step; the controller still samples at 1 ms, as in any run).
From Exudyn's errors at its steps (a power law) the script finds the step at which Exudyn's
error equals each FMU's, and gives the ratio of Exudyn's time there (its time per step is about
constant, so the time at the nearest measured step scaled by the step ratio) to the FMU's.

OpenBLAS is limited to one thread (idle BLAS threads spin on a 2-core machine). Prints Markdown.

    .venv/bin/python bench/car_vs_exudyn.py [--repeat 2] [--t-end 12]
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import platform
import shlex
import shutil
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "bench"))

from exudyn_reference import car_fmu as cf  # noqa: E402
from exudyn_reference import full_car as fc  # noqa: E402
from exudyn_reference.runner import EXUDYN_DEFAULT_NEWTON, REFERENCE_NEWTON, relative_rms_error  # noqa: E402
from side_by_side_double_wishbone import matched_step  # noqa: E402

DT = 1e-3
ACCELERATIONS = cf.BODY_ACCELERATIONS + cf.CORNER_ACCELERATIONS
OUTPUTS = ACCELERATIONS + cf.TYRE_FORCES
#: name, model, start values of the FMU runs
FMU_RUNS = (("SemiActiveCar, map dampers, standard controller", "SemiActiveCar", {}),
            ("SemiActiveCar, map dampers, standard controller, max_step 0.5 ms", "SemiActiveCar",
             {"max_step": 5e-4}),
            ("SemiActiveCar, hydraulic dampers, standard controller", "SemiActiveCar",
             {"damper_model": 2}),
            ("CarPlant, linear dampers, passive", "CarPlant", {"damper_model": 0}))
#: the finest internal step the car FMUs accept (their max_step is at least 0.2 ms)
FINE_MAX_STEP = 2e-4


def run_fmu_in_process(model: str, t_end: float, start_values: dict):
    """One run through fmpy's FMU2Slave: (wall and CPU time inside fmi2DoStep, outputs)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    path = str(cf.fmu_path(model))
    md = read_model_description(path)
    unzip = extract(path)
    var = {v.name: v for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, stopTime=t_end)
    for name, value in start_values.items():
        vr = [var[name].valueReference]
        if var[name].type == "Integer":
            fmu.setInteger(vr, [int(value)])
        else:
            fmu.setReal(vr, [float(value)])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    out_vr = [var[n].valueReference for n in OUTPUTS]
    n = int(round(t_end / DT))
    rows = np.empty((n + 1, len(OUTPUTS)))
    rows[0] = fmu.getReal(out_vr)
    wall = cpu = 0.0
    for k in range(n):
        w0, c0 = time.perf_counter(), time.process_time()
        fmu.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
        wall += time.perf_counter() - w0
        cpu += time.process_time() - c0
        rows[k + 1] = fmu.getReal(out_vr)
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzip, ignore_errors=True)
    out = {name: rows[:, i] for i, name in enumerate(OUTPUTS)}
    out["time"] = np.arange(n + 1) * DT
    return wall, cpu, out


def exudyn_names(names):
    return tuple(cf.EXUDYN_SIGNAL[n] for n in names)


def largest_error(run: dict, reference: dict, names, static=0.0) -> float:
    """Largest RMS(run - reference) / RMS(reference - static) over names, on the run's grid (a
    multiple of the reference's). static 0: the accelerations; None: the value at t = 0 (the
    tyre forces' static loads, so the ratio is one of the dynamic part)."""
    every = int(round((run["time"][1] - run["time"][0]) / (reference["time"][1] - reference["time"][0])))
    return max(relative_rms_error(np.asarray(run[n]), np.asarray(reference[n])[::every], static=static)
               for n in names)


#: Exudyn's order of convergence on the road (measured: the error falls 4.0x per halving)
ORDER = 2


def richardson(coarse: dict, fine: dict, names, order: int) -> dict:
    """Extrapolation of runs at h and h/2 (same grid) for an error ~ h^order."""
    out = {"time": fine["time"]}
    for n in names:
        f = np.asarray(fine[n])
        out[n] = f + (f - np.asarray(coarse[n])) / (2 ** order - 1)
    return out


def exudyn(road: dict, t_end, h, newton=EXUDYN_DEFAULT_NEWTON, solver="dense"):
    grid = np.arange(int(round(t_end / max(h, DT))) + 1) * max(h, DT)
    return fc.simulate_full_car(road, grid, h=h, newton=newton, linear_solver=solver)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=2, help="best of N for every time (default 2)")
    ap.add_argument("--t-end", type=float, default=12.0)
    ap.add_argument("--steps", default="0.5,1,2", help="Exudyn steps [ms] (default 0.5,1,2)")
    ap.add_argument("--solvers", default="dense,sparse", help="Exudyn linear solvers")
    ap.add_argument("--reference-step", type=float, default=0.25,
                    help="Exudyn step of the reference [ms]; Richardson with half of it")
    args = ap.parse_args(argv)
    steps = tuple(float(s) * 1e-3 for s in args.steps.split(","))
    solvers = tuple(args.solvers.split(","))
    t_end, steps_fmu = args.t_end, int(round(args.t_end / DT))

    import exudyn as exu
    import fmpy

    cmd = " ".join(shlex.quote(a) for a in ["python", "bench/car_vs_exudyn.py"]
                   + (argv if argv is not None else sys.argv[1:]))
    print(f"# Full car: our FMUs against Exudyn, embedded road, {t_end:g} s\n")
    print(f"- machine: {platform.machine()}, {os.cpu_count()} logical CPUs, load average "
          f"{os.getloadavg()[0]:.1f} at the start; Python {platform.python_version()}, "
          f"exudyn {exu.__version__}, fmpy {fmpy.__version__}; best of {args.repeat}")

    road = cf.embedded_road(t_end).exact()
    h_ref = args.reference_step * 1e-3
    runs = [exudyn(road, t_end, h, newton=REFERENCE_NEWTON) for h in (h_ref, h_ref / 2)]
    reference = richardson(*runs, exudyn_names(OUTPUTS), ORDER)
    ref_fmu_names = {n: reference[cf.EXUDYN_SIGNAL[n]] for n in OUTPUTS}
    ref_fmu_names["time"] = reference["time"]
    print(f"- Exudyn's road: the generator's; reference: Richardson (order "
          f"{ORDER}) of Exudyn at {h_ref * 1e3:g} and {h_ref * 5e2:g} ms "
          f"(Newton 1e-10); the two differ by "
          f"{largest_error(runs[0], runs[1], exudyn_names(ACCELERATIONS)):.2e} (body accelerations)")

    ex_time = {(h, s): [] for h in steps for s in solvers}
    ex_runs = {}
    fmu_time = {name: [] for name, _, _ in FMU_RUNS}
    fmu_out = {}
    for _ in range(args.repeat):
        for h in steps:
            for s in solvers:
                ex_runs[h, s] = exudyn(road, t_end, h, solver=s)
                ex_time[h, s].append((ex_runs[h, s]["wall_time"], ex_runs[h, s]["cpu_time"]))
        for name, model, sv in FMU_RUNS:
            wall, cpu, fmu_out[name] = run_fmu_in_process(model, t_end, sv)
            fmu_time[name].append((wall, cpu))

    # accuracy
    ex_error = {h: largest_error(ex_runs[h, solvers[0]], reference, exudyn_names(ACCELERATIONS))
                for h in steps}
    ex_tyre = {h: largest_error(ex_runs[h, solvers[0]], reference, exudyn_names(cf.TYRE_FORCES), None)
               for h in steps}
    fmu_error, fmu_tyre, fmu_against = {}, {}, {}
    fine_map = run_fmu_in_process("SemiActiveCar", t_end, {"max_step": FINE_MAX_STEP})[2]
    for name, model, sv in FMU_RUNS:
        if model == "CarPlant":
            ref, against = ref_fmu_names, "the Exudyn reference"
        elif sv.get("damper_model", 1) == 1:
            ref, against = fine_map, f"itself at max_step {FINE_MAX_STEP * 1e3:g} ms"
        else:
            continue      # the hydraulic dampers: timed only (a fine run costs 8x)
        fmu_error[name] = largest_error(fmu_out[name], ref, ACCELERATIONS)
        fmu_tyre[name] = largest_error(fmu_out[name], ref, cf.TYRE_FORCES, None)
        fmu_against[name] = against
    plant = next(name for name, model, _ in FMU_RUNS if model == "CarPlant")
    fine_plant = run_fmu_in_process("CarPlant", t_end, {"damper_model": 0, "max_step": FINE_MAX_STEP})[2]
    fine_plant_error = largest_error(fine_plant, ref_fmu_names, ACCELERATIONS)
    plant_integration = largest_error(fmu_out[plant], fine_plant, ACCELERATIONS)

    print("\n| run | step | wall per simulated s [s] | CPU per simulated s [s] | per step [us] "
          "| real-time factor | body acceleration error | tyre force error |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    best_ex = {}
    for h in steps:
        for s in solvers:
            wall, cpu = min(w for w, _ in ex_time[h, s]), min(c for _, c in ex_time[h, s])
            best_ex[h] = min(best_ex.get(h, (np.inf, np.inf)), (wall, cpu))
            print(f"| Exudyn SolveDynamic, {s} | {h * 1e3:g} ms | {wall / t_end:.3f} | "
                  f"{cpu / t_end:.3f} | {wall / (t_end / h) * 1e6:.0f} | {t_end / wall:.2f}x | "
                  f"{100 * ex_error[h]:.4f} % | {100 * ex_tyre[h]:.4f} % |")
    for name, _, _ in FMU_RUNS:
        wall, cpu = min(w for w, _ in fmu_time[name]), min(c for _, c in fmu_time[name])
        acc = (f"{100 * fmu_error[name]:.4f} % | {100 * fmu_tyre[name]:.4f} %" if name in fmu_error
               else "not measured | not measured")
        print(f"| {name}: fmi2DoStep | 1 ms | {wall / t_end:.3f} | {cpu / t_end:.3f} | "
              f"{wall / steps_fmu * 1e6:.0f} | {t_end / wall:.2f}x | {acc} |")
    print(f"\n- accuracy: Exudyn and CarPlant against the Exudyn reference; SemiActiveCar against "
          f"itself at max_step {FINE_MAX_STEP * 1e3:g} ms. CarPlant at max_step "
          f"{FINE_MAX_STEP * 1e3:g} ms against the Exudyn reference: {100 * fine_plant_error:.4f} %; "
          f"CarPlant at 1 ms against itself at {FINE_MAX_STEP * 1e3:g} ms (its integration "
          f"error): {100 * plant_integration:.6f} %")

    errors = [ex_error[h] for h in steps]
    for name in fmu_error:
        wall = min(w for w, _ in fmu_time[name])
        cpu = min(c for _, c in fmu_time[name])
        line = ", ".join(f"{h * 1e3:g} ms {best_ex[h][0] / wall:.2f}x (CPU {best_ex[h][1] / cpu:.2f}x)"
                         for h in steps)
        print(f"- {name}: Exudyn at each step (its faster linear solver) / this FMU, wall: {line}")
        h_star, order = matched_step(steps, errors, fmu_error[name])
        nearest = min(steps, key=lambda h: abs(np.log(h / h_star)))
        scale = nearest / h_star
        print(f"  - matched body-acceleration accuracy ({100 * fmu_error[name]:.4f} %, against "
              f"{fmu_against[name]}): Exudyn's error grows as h^{order:.2f} and equals it at "
              f"h = {h_star * 1e3:.3g} ms; Exudyn's time there (its {nearest * 1e3:g} ms time x "
              f"{scale:.2f}) / FMU: **{best_ex[nearest][0] * scale / wall:.1f}x** wall, "
              f"{best_ex[nearest][1] * scale / cpu:.1f}x CPU")
    print(f"\nGoals of the issue: at least 10x faster than Exudyn (matched accuracy) and at least "
          f"100x real time on one core ({t_end:g} s in {t_end / 100:.2f} s, "
          f"{DT / 100 * 1e6:.0f} us per 1 ms step).")
    print(f"\nReproduce (after `cargo run --release -- pack`): `{cmd}`")
    return 0


if __name__ == "__main__":
    sys.exit(main())
