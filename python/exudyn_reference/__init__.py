"""Independent Exudyn reference for the DoubleWishbone FMU (double_a_arm.json, paper A).

Usage::

    from exudyn_reference import simulate, static_equilibrium, eigenvalues, make_road
    res = simulate("step", t_end=3.0)           # dict of numpy arrays, 1 ms grid
"""
from .spec import load_spec, spec_path
from .road import (make_road, road_table, ROAD_CASES, StaticRoad, StepRoad, SineRoad,
                   IsoRoad, TabulatedRoad, HermiteRoad)
from .model import Params, build_model, J5_AXES
from .runner import (simulate, static_equilibrium, eigenvalues, growth_rate, solve_static,
                     step_convergence, relative_rms_error, rms, REFERENCE_STEP,
                     OUTPUT_INTERVAL, OUTPUT_NAMES, REFERENCE_NEWTON, EXUDYN_DEFAULT_NEWTON)
from . import runner
from .fmu import run_fmu, default_fmu_path, FMU_OUTPUTS
__all__ = [n for n in dir() if not n.startswith("_")]
