#!/usr/bin/env python3
"""One Exudyn run of a reference model, for instruction counts of Exudyn's solver under callgrind.

Builds the model and its road first, then runs ``SolveDynamic`` once (generalised-alpha, Exudyn's
default Newton settings, as in the benchmarks' timed runs):

* ``--model double_wishbone``: the quarter car of ``python/exudyn_reference`` on the ISO 8608
  class C road at 20 m/s sampled at 1 ms (cubic Hermite, the road the FMU is given), as
  ``bench/side_by_side_double_wishbone.py`` times it;
* ``--model car``: the full car of ``python/exudyn_reference/full_car.py`` on the car FMUs'
  embedded road (FourPosterRoad sampled at 1/8 ms through fmpy, cubic Hermite), as
  ``bench/car_vs_exudyn.py`` times it (needs ``fmu/FourPosterRoad.fmu``).

Instructions per step of Exudyn's solver (its steps, with the Python user functions they call), the
difference of two lengths so that the model's set-up cancels::

    for t in 0.1 0.2; do valgrind --tool=callgrind --toggle-collect='CSolverBase::SolveSteps*' \\
        --callgrind-out-file=ex$t.out .venv/bin/python bench/exudyn_run.py --model car --t-end $t; done
    # (summary of ex0.2.out - summary of ex0.1.out) / 100 steps at the default 1 ms
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))

import numpy as np  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", choices=("double_wishbone", "car"), default="car")
    ap.add_argument("--t-end", type=float, default=1.0, help="simulated time [s] (default 1)")
    ap.add_argument("--step", type=float, default=1e-3, help="Exudyn's step [s] (default 1e-3)")
    ap.add_argument("--solver", choices=("dense", "sparse"), default="sparse",
                    help="linear solver of the car (default sparse, its faster one)")
    args = ap.parse_args(argv)
    if args.model == "double_wishbone":
        import exudyn_reference as er

        road = er.HermiteRoad.sampled(er.make_road("iso_C"), args.t_end, 1e-3)
        res = er.simulate(road, args.t_end, args.step,
                          out_dt=max(args.step, 1e-3), newton=er.EXUDYN_DEFAULT_NEWTON)
    else:
        from exudyn_reference import car_fmu as cf
        from exudyn_reference import full_car as fc
        from exudyn_reference.runner import EXUDYN_DEFAULT_NEWTON

        road = cf.embedded_road(args.t_end).exact()
        grid = np.arange(int(round(args.t_end / args.step)) + 1) * args.step
        res = fc.simulate_full_car(road, grid, h=args.step, newton=EXUDYN_DEFAULT_NEWTON,
                                   linear_solver=args.solver)
    print(f"{args.model}: {args.t_end:g} s at {args.step * 1e3:g} ms, SolveDynamic "
          f"{res['wall_time']:.3f} s wall")


if __name__ == "__main__":
    main()
