"""Independent Exudyn references built from the project's mechanism files.

The double A-arm quarter car (``mechanisms/double_a_arm.json``, reference of the DoubleWishbone
FMU) and the full car (``mechanisms/full_car.json``).

Usage::

    from exudyn_reference import simulate, static_equilibrium, eigenvalues, make_road
    res = simulate("step", t_end=3.0)           # dict of numpy arrays, 1 ms grid
"""
from .mechanism import load_mechanism, mechanism_path, Mechanism, MechanismError, PROJECT_ROOT
from .road import (make_road, road_table, ROAD_CASES, StaticRoad, StepRoad, SineRoad,
                   IsoRoad, TabulatedRoad, HermiteRoad)
from .model import Params, build_model, MECHANISM_FILES
from .runner import (simulate, static_equilibrium, eigenvalues, growth_rate, solve_static,
                     step_convergence, relative_rms_error, rms, REFERENCE_STEP,
                     OUTPUT_INTERVAL, OUTPUT_NAMES, REFERENCE_NEWTON, EXUDYN_DEFAULT_NEWTON)
from . import runner, full_car
from .fmu import run_fmu, default_fmu_path, reference_arguments, FMU_OUTPUTS, REACTION_OUTPUTS
__all__ = [n for n in dir() if not n.startswith("_")]
