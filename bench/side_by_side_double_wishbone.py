#!/usr/bin/env python3
"""Side-by-side wall time: Exudyn reference vs DoubleWishbone FMU (via fmpy).

Same machine, same run, same road (ISO 8608 class C, 20 m/s, 12 s):

(a) Exudyn (python/exudyn_reference), generalised-alpha at the reference step
    that met the step-halving accuracy criterion (REFERENCE_STEP = 5e-4 s),
    1 ms sensor output. Timed: mbs.SolveDynamic only, and the whole run
    (model build + solve + output collection). Two road evaluations inside
    the tyre user function: the analytic ISO sum (677 cosines per call), and a
    cubic Hermite interpolation of the same 1 ms (z, dz) table the FMU gets
    (differs from the analytic road by < 1e-4 % in the outputs, 2.5x faster).
    The Hermite figure is the one used for the ratio.
(b) FMU in a compiled host: `suspension-fmu run DoubleWishbone.fmu --input
    road.csv` (this project's Rust FMI host: unzip, dlopen, fmi2 calling
    sequence, all outputs read and written as CSV every 1 ms). Timed: the
    whole process, and the time inside fmi2DoStep as the host measures it.
    This pair (Exudyn's SolveDynamic vs the FMU's fmi2DoStep, both compiled
    solvers) gives the headline ratio.
(c) FMU through fmpy.simulate_fmu at its default settings (communication step =
    output interval = 1 ms, inputs z_road/dz_road as a 1 ms table), FMU
    extracted once beforehand, and a bare FMU2Slave loop in Python: these show
    what a Python host adds.

Exudyn runs at its own default Newton tolerances (relative 1e-8, absolute 1e-10;
`er.EXUDYN_DEFAULT_NEWTON`): tighter ones change its outputs by < 1e-6 of their
RMS and only cost it time. The converged reference below uses 1e-10.

Accuracy: every run is compared with a converged reference, the Richardson
extrapolation of Exudyn at h and h/2 with the analytic road (generalised-alpha
is second order here: its error quarters with each halving). From Exudyn's
errors at 0.5, 1 and 2 ms (a power law fitted through them) the script also
finds the Exudyn step with the FMU's a1 error and gives the ratio at that
matched accuracy.

Exudyn and the compiled-host FMU run alternate within every repetition, so a
change of machine speed during the run hits both. Best of N for every figure.
OpenBLAS is limited to one thread: numpy's idle BLAS threads otherwise spin on
this 2-core machine and steal time from whatever is being timed.
Prints a Markdown table.

    python bench/side_by_side_double_wishbone.py [--repeat 3] [--t-end 12] [--fmu PATH]

Until the FMU exists it reports the Exudyn time and that the FMU is missing.
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import exudyn_reference as er  # noqa: E402
from exudyn_reference.fmu import FMU_OUTPUTS, default_fmu_path, start_values  # noqa: E402


def bench_exudyn(t_end, h, repeat, hermite=False, newton=er.EXUDYN_DEFAULT_NEWTON):
    solve, total = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        road = er.make_road("iso_C")
        if hermite:
            road = er.HermiteRoad.sampled(road, t_end, 1e-3)
        # Output every 1 ms, or every step when the step is longer.
        res = er.simulate(road, t_end, h, out_dt=max(h, 1e-3), newton=newton)
        total.append(time.perf_counter() - t0)
        solve.append(res["wall_time"])
    return min(solve), min(total), res


#: Exudyn also runs at the FMU's step (like for like) and at twice it (the coarsest step whose
#: accuracy a user might still accept), each with its accuracy, so every ratio has its error beside it.
COARSE_STEPS = (1e-3, 2e-3)


def cli_path() -> Path:
    """The release build of this project's CLI (built by `cargo run --release -- pack`)."""
    return ROOT / "target" / "release" / "suspension-fmu"


def bench_fmu_compiled_host(fmu_path, t_end, workdir, out_dt=1e-3):
    """One `suspension-fmu run` of the FMU on the road table: (process wall time, seconds
    inside fmi2DoStep, results as a dict of numpy arrays)."""
    road = er.make_road("iso_C")
    table = er.road_table(road, t_end, out_dt)
    road_csv = Path(workdir) / "road.csv"
    if not road_csv.exists():
        np.savetxt(road_csv, np.column_stack([table["time"], table["z_road"], table["dz_road"]]),
                   delimiter=",", header="time,z_road,dz_road", comments="", fmt="%.17g")
    out_csv = Path(workdir) / "fmu_out.csv"
    t0 = time.perf_counter()
    done = subprocess.run([str(cli_path()), "run", str(fmu_path), "--input", str(road_csv),
                           "--stop-time", repr(t_end), "--step", repr(out_dt), "--out", str(out_csv)],
                          check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    m = re.search(r"of which ([0-9.]+) s inside fmi2DoStep", done.stdout)
    if not m:
        raise RuntimeError(f"unexpected output of suspension-fmu run: {done.stdout!r}")
    data = np.genfromtxt(out_csv, delimiter=",", names=True)
    return wall, float(m.group(1)), {n: data[n] for n in data.dtype.names}


def bench_fmu(fmu_path, t_end, repeat, out_dt=1e-3):
    import fmpy
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave

    road = er.make_road("iso_C")
    table = er.road_table(road, t_end, out_dt)
    unzip = tempfile.mkdtemp(prefix="dw_bench_")
    try:
        fmpy.extract(str(fmu_path), unzip)
        md = read_model_description(unzip)
        sv = start_values({}, "revolute", False)

        t_sim = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = fmpy.simulate_fmu(unzip, start_time=0.0, stop_time=t_end,
                                    output_interval=out_dt, input=table, start_values=sv,
                                    output=FMU_OUTPUTS, model_description=md)
            t_sim.append(time.perf_counter() - t0)

        vr = {v.name: v.valueReference for v in md.modelVariables}
        vin = [vr["z_road"], vr["dz_road"]]
        vout = [vr[n] for n in FMU_OUTPUTS]
        n = int(round(t_end / out_dt))
        t_loop, t_step = [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                            modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0, stopTime=t_end)
            fmu.enterInitializationMode()
            fmu.setInteger([vr["joint_a"]], [0])
            fmu.setBoolean([vr["tyre_liftoff"]], [False])
            fmu.setReal(vin, [float(table["z_road"][0]), float(table["dz_road"][0])])
            fmu.exitInitializationMode()
            ts = 0.0
            zr, dzr = table["z_road"], table["dz_road"]
            for k in range(n):
                fmu.setReal(vin, [float(zr[k]), float(dzr[k])])
                a = time.perf_counter()
                fmu.doStep(currentCommunicationPoint=k * out_dt, communicationStepSize=out_dt)
                ts += time.perf_counter() - a
                fmu.getReal(vout)
            fmu.terminate()
            fmu.freeInstance()
            t_loop.append(time.perf_counter() - t0)
            t_step.append(ts)
        return min(t_sim), min(t_loop), min(t_step), res
    finally:
        shutil.rmtree(unzip, ignore_errors=True)


def richardson(coarse, fine, names=("a1", "tyre_force")):
    """Second-order Richardson extrapolation of two Exudyn runs at h and h/2 (same 1 ms grid)."""
    out = {"time": fine["time"]}
    for n in names:
        f = np.asarray(fine[n])
        out[n] = f + (f - np.asarray(coarse[n])) / 3.0
    return out


def matched_step(steps, errors, target):
    """Step at which a power law error = C h^p fitted through (steps, errors) equals target."""
    p, log_c = np.polyfit(np.log(steps), np.log(errors), 1)
    return float(np.exp((np.log(target) - log_c) / p)), float(p)


def coarse_error(coarse, reference, name):
    """Relative RMS error of a (possibly coarser) run on its own output grid."""
    every = round((coarse["time"][1] - coarse["time"][0]) / (reference["time"][1] - reference["time"][0]))
    ref = np.asarray(reference[name])[::every]
    n = min(len(ref), len(coarse[name]))
    return er.relative_rms_error(np.asarray(coarse[name])[:n], ref[:n], static=None)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="best of N (default 3)")
    ap.add_argument("--t-end", type=float, default=12.0)
    ap.add_argument("--h", type=float, default=er.REFERENCE_STEP, help="Exudyn step [s]")
    ap.add_argument("--fmu", type=Path, default=default_fmu_path())
    args = ap.parse_args(argv)

    import exudyn
    import fmpy

    cmd = " ".join(shlex.quote(a) for a in [sys.executable, str(Path(__file__).resolve())]
                   + (argv if argv is not None else sys.argv[1:]))
    print(f"# DoubleWishbone: Exudyn reference vs FMU, iso_C road, {args.t_end:g} s\n")
    print(f"- machine: {platform.node()} {platform.machine()}, {os.cpu_count()} logical CPUs, "
          f"{platform.python_implementation()} {platform.python_version()}, "
          f"exudyn {exudyn.__version__}, fmpy {fmpy.__version__}")
    print(f"- best of {args.repeat}; Exudyn generalised-alpha h = {args.h:g} s "
          f"(rho_inf {er.runner.SPECTRAL_RADIUS}), 1 ms output; FMU default settings via "
          f"fmpy.simulate_fmu, 1 ms communication/output interval")

    # The converged reference: analytic road, Newton converged to 1e-10 (one run each).
    ex_solve_a, ex_total_a, ex_res = bench_exudyn(args.t_end, args.h, 1, newton=er.REFERENCE_NEWTON)
    reference = richardson(ex_res, bench_exudyn(args.t_end, args.h / 2, 1,
                                                newton=er.REFERENCE_NEWTON)[2])
    fmu_ok = args.fmu.is_file() and cli_path().is_file()
    ex_solve, ex_total, host_wall, host_step = [], [], [], []
    ex_coarse = {h: [] for h in COARSE_STEPS}
    coarse_res = {}
    host_res = None
    with tempfile.TemporaryDirectory(prefix="dw_side_by_side_") as work:
        for _ in range(args.repeat):
            solve, total, last_reference_run = bench_exudyn(args.t_end, args.h, 1, hermite=True)
            ex_solve.append(solve)
            ex_total.append(total)
            for h in COARSE_STEPS:
                solve, _, coarse_res[h] = bench_exudyn(args.t_end, h, 1, hermite=True)
                ex_coarse[h].append(solve)
            if fmu_ok:
                wall, step, host_res = bench_fmu_compiled_host(args.fmu, args.t_end, work)
                host_wall.append(wall)
                host_step.append(step)
    paired = [e / f for e, f in zip(ex_solve, host_step)]
    paired_coarse = {h: [e / f for e, f in zip(ex_coarse[h], host_step)] for h in COARSE_STEPS}
    exudyn_times = {args.h: list(ex_solve), **ex_coarse}
    ex_solve, ex_total = min(ex_solve), min(ex_total)
    rows = [("Exudyn `mbs.SolveDynamic`, analytic ISO road in the tyre user function, Newton "
             "to 1e-10 (the reference run, once)", ex_solve_a),
            ("Exudyn `mbs.SolveDynamic`, road = same 1 ms table as the FMU, cubic Hermite", ex_solve),
            ("Exudyn whole run (Hermite road; build + solve + collect)", ex_total)]
    rows += [(f"Exudyn `mbs.SolveDynamic` at h = {h * 1e3:g} ms (Hermite road)", min(ex_coarse[h]))
             for h in COARSE_STEPS]
    if fmu_ok:
        rows += [("FMU in the compiled host `suspension-fmu run`, whole process", min(host_wall)),
                 ("FMU in the compiled host, time inside `fmi2DoStep`", min(host_step))]
        try:
            f_sim, f_loop, f_step, f_res = bench_fmu(args.fmu, args.t_end, args.repeat)
            rows += [("FMU via `fmpy.simulate_fmu` (default settings)", f_sim),
                     ("FMU bare FMU2Slave loop (set/doStep/get in Python)", f_loop),
                     ("FMU time inside `fmi2DoStep` timed from Python (adds ctypes + timer)", f_step)]
        except Exception as exc:  # report, don't hide
            print(f"\n**fmpy run failed**: {type(exc).__name__}: {exc}")
    print()
    print("| run | wall time [s] | real-time factor | Exudyn solve (Hermite) / this |")
    print("|---|---:|---:|---:|")
    for name, t in rows:
        print(f"| {name} | {t:.4f} | {args.t_end / t:.1f}x | {ex_solve / t:.2f} |")
    print()
    if fmu_ok:
        print(f"- **ratio Exudyn SolveDynamic / FMU fmi2DoStep (compiled host): "
              f"{ex_solve / min(host_step):.1f}x**; whole Exudyn run / whole host process: "
              f"{ex_total / min(host_wall):.1f}x")
        for h in COARSE_STEPS:
            print(f"- ratio Exudyn SolveDynamic at h = {h * 1e3:g} ms / FMU fmi2DoStep: "
                  f"{min(ex_coarse[h]) / min(host_step):.1f}x")
        print(f"- the same ratios paired within each repetition (robust to the machine's speed "
              f"drifting): h = {args.h * 1e3:g} ms "
              f"{', '.join(f'{r:.1f}' for r in paired)} (median {np.median(paired):.1f}x)")
        for h in COARSE_STEPS:
            print(f"  - h = {h * 1e3:g} ms {', '.join(f'{r:.1f}' for r in paired_coarse[h])} "
                  f"(median {np.median(paired_coarse[h]):.1f}x)")
        steps = (args.h,) + COARSE_STEPS
        exudyn_runs = {args.h: last_reference_run, **coarse_res}
        fmu_error = {}
        for name in ("a1", "tyre_force"):
            fmu_error[name] = er.relative_rms_error(np.asarray(host_res[name]), reference[name],
                                                    static=None)
            exudyn = ", ".join(f"h = {h * 1e3:g} ms {100 * coarse_error(exudyn_runs[h], reference, name):.3f} %"
                               for h in steps)
            print(f"- accuracy against the converged reference (Richardson, Exudyn at "
                  f"{args.h * 1e3:g} and {args.h * 5e2:g} ms, analytic road), RMS error of the dynamic "
                  f"part: {name}: FMU {100 * fmu_error[name]:.3f} %; Exudyn (Hermite road) {exudyn}")
        a1_errors = [coarse_error(exudyn_runs[h], reference, "a1") for h in steps]
        h_star, order = matched_step(steps, a1_errors, fmu_error["a1"])
        # Exudyn's time is inversely proportional to its step (0.5 -> 1 -> 2 ms: 1.9x, 2.0x):
        # scale the time of the measured step nearest to h*.
        nearest = min(steps, key=lambda h: abs(np.log(h / h_star)))
        matched = [c * (nearest / h_star) / f for c, f in zip(exudyn_times[nearest], host_step)]
        print(f"- Exudyn's a1 error grows as h^{order:.2f}; it equals the FMU's at h = "
              f"{h_star * 1e3:.2f} ms. Ratio at that matched a1 accuracy (Exudyn's time at "
              f"{nearest * 1e3:g} ms scaled by {nearest * 1e3:g} ms / h, paired): "
              f"{', '.join(f'{r:.1f}' for r in matched)} (median {np.median(matched):.1f}x)")
    else:
        print(f"- FMU or CLI missing: `{args.fmu}` / `{cli_path()}` (build: `cd {ROOT} && "
              f"cargo run --release -- pack`); only the Exudyn times are reported")
    print(f"\nReproduce: `{cmd}`")
    return 0


if __name__ == "__main__":
    sys.exit(main())
