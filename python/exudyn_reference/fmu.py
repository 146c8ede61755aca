"""Run the project's DoubleWishbone FMU through fmpy with the same road as Exudyn.

FMU interface (fixed by the issue): inputs ``z_road``, ``dz_road``; parameters
``m1..m4, Ks, Ns, Kt, Nt, Ls0, joint_a`` (0 revolute, 1 cylindrical),
``tyre_liftoff``; outputs ``z1, v1, a1, z_wheel, spring_length, spring_force, damper_force,
tyre_force, travel, constraint_violation, velocity_violation`` and the joints' reactions
``reaction_J<1..5>_<x|y|z>``.
"""
from __future__ import annotations

import os
import time as _time
from pathlib import Path

import numpy as np

from .road import make_road, road_table
from .mechanism import PROJECT_ROOT

FMU_OUTPUTS = ["z1", "v1", "a1", "z_wheel", "spring_length", "spring_force", "damper_force",
               "tyre_force", "travel", "constraint_violation"]
#: the reaction forces of the five joints on their second bodies, global axes
REACTION_OUTPUTS = [f"reaction_J{j}_{a}" for j in range(1, 6) for a in "xyz"]
#: Exudyn Params name -> FMU parameter name
PARAM_MAP = {"m1": "m1", "m2": "m2", "m3": "m3", "m4": "m4", "Ks": "Ks", "Ns": "Ns",
             "Kt": "Kt", "Nt": "Nt", "L0": "Ls0"}
JOINT_A = {"revolute": 0, "cylindrical": 1}
#: the mechanism file the FMU is built from; its joint_a sets the type of the file's joint at a
FMU_MECHANISM = "double_a_arm.json"


def default_fmu_path() -> Path:
    """$DOUBLE_WISHBONE_FMU, else $SFMU_FMU_DIR/DoubleWishbone.fmu (the host
    tests' convention), else <project>/fmu/DoubleWishbone.fmu."""
    if os.environ.get("DOUBLE_WISHBONE_FMU"):
        return Path(os.environ["DOUBLE_WISHBONE_FMU"])
    d = Path(os.environ.get("SFMU_FMU_DIR", PROJECT_ROOT / "fmu"))
    return d / "DoubleWishbone.fmu"


def start_values(overrides: dict | None = None, joint_a="revolute", tyre_liftoff=False):
    """fmpy start_values for the given Exudyn-style parameter overrides."""
    sv = {}
    for k, v in (overrides or {}).items():
        sv[PARAM_MAP[k]] = float(v)
    sv["joint_a"] = JOINT_A[joint_a]
    sv["tyre_liftoff"] = bool(tyre_liftoff)
    return sv


def reference_arguments(fmu_start_values: dict) -> dict:
    """Keyword arguments of ``runner.simulate`` and ``runner.static_equilibrium`` for the Exudyn
    model of the FMU with the start values ``fmu_start_values`` (FMU names): ``params`` (Exudyn
    names), ``joint_a``, ``tyre_liftoff`` and ``mechanism``, the FMU's own mechanism file."""
    names = {v: k for k, v in PARAM_MAP.items()}
    joint = {v: k for k, v in JOINT_A.items()}
    sv = dict(fmu_start_values)
    return {"joint_a": joint[int(sv.pop("joint_a", 0))],
            "tyre_liftoff": bool(sv.pop("tyre_liftoff", False)),
            "params": {names[k]: float(v) for k, v in sv.items()}, "mechanism": FMU_MECHANISM}


def run_fmu(road="step", t_end=3.0, overrides=None, joint_a="revolute", tyre_liftoff=False,
            fmu_path=None, output_interval=1e-3, input_dt=1e-3, outputs=FMU_OUTPUTS,
            fmu_start_values=None, **kw):
    """simulate_fmu with input signals z_road, dz_road sampled every input_dt.

    The start values are ``fmu_start_values`` (FMU names) when given, else ``start_values``
    of ``overrides`` (Exudyn names), ``joint_a`` and ``tyre_liftoff``. ``fmu_path`` may be the
    .fmu or an extracted directory. Returns (result structured array, wall time of
    simulate_fmu [s])."""
    import fmpy

    road = make_road(road) if isinstance(road, str) else road
    path = Path(fmu_path) if fmu_path is not None else default_fmu_path()
    inp = road_table(road, t_end, input_dt)
    sv = (dict(fmu_start_values) if fmu_start_values is not None
          else start_values(overrides, joint_a, tyre_liftoff))
    t0 = _time.perf_counter()
    res = fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=t_end,
                            output_interval=output_interval, input=inp, start_values=sv,
                            output=list(outputs), **kw)
    return res, _time.perf_counter() - t0
