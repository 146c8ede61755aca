"""The project's car FMUs next to the Exudyn full car: the road both see, and fmpy runs.

The car FMUs (``CarPlant``, ``SemiActiveCar``) drive their four posts with the rig's embedded
road generator (the filtered white noise of "Optimization of mechatronic systems: application to
a modern car equipped with a semi-active suspension"), which the ``FourPosterRoad`` FMU also
plays with the same defaults. The car evaluates that generator exactly at every RK stage (its
height and rate at the time since the run started; only road inputs from a host are held over
the communication step).

For the Exudyn model to see the same road, ``embedded_road`` samples FourPosterRoad ``fine``
times per communication step (its outputs are the generator's exact z and dz, both continuous)
and ``EmbeddedRoad.exact`` interpolates them (cubic Hermite) in the tyre user functions.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .mechanism import PROJECT_ROOT

CORNERS = ("FL", "FR", "RL", "RR")
ROAD_OUTPUTS = tuple(f"{p}z_road_{c}" for p in ("", "d") for c in CORNERS)
#: the car FMUs' output -> the Exudyn full car's signal of the same definition
EXUDYN_SIGNAL = {
    **{f"{s}_{c}": f"{s}_{c}" for s in ("a_body", "F_tyre", "rattle", "v_rattle") for c in CORNERS},
    **{f"{b}{fmu}": f"{b}{ex}" for b in ("heave", "roll", "pitch")
       for fmu, ex in (("", ""), ("_rate", "_dot"), ("_acceleration", "_ddot"))},
}
#: the body accelerations compared (item 8 and the benchmark's accuracy)
BODY_ACCELERATIONS = ("heave_acceleration", "pitch_acceleration", "roll_acceleration")
TYRE_FORCES = tuple(f"F_tyre_{c}" for c in CORNERS)
CORNER_ACCELERATIONS = tuple(f"a_body_{c}" for c in CORNERS)


def fmu_path(model: str) -> Path:
    """<$SFMU_FMU_DIR or project>/fmu/<model>.fmu (the host tests' convention)."""
    return Path(os.environ.get("SFMU_FMU_DIR", PROJECT_ROOT / "fmu")) / f"{model}.fmu"


@dataclass
class EmbeddedRoad:
    """The embedded road at the communication points t_k = k dt: arrays of shape (4, n + 1);
    and the generator's samples ``fine`` times per step (z, dz: exact and continuous)."""
    dt: float
    z: np.ndarray
    dz: np.ndarray
    fine_time: np.ndarray
    fine_z: np.ndarray
    fine_dz: np.ndarray

    @property
    def time(self) -> np.ndarray:
        return np.arange(self.z.shape[1]) * self.dt

    def exact(self) -> dict:
        """corner -> the generator's road itself: cubic Hermite interpolation of the fine samples
        (continuous in z and dz like the generator, whose curvature jumps only at the steps'
        nodes, which are samples: within ~1e-12 m of it)."""
        from .road import HermiteRoad

        return {c: HermiteRoad(self.fine_time, self.fine_z[i], self.fine_dz[i], name=c)
                for i, c in enumerate(CORNERS)}


def embedded_road(t_end: float, dt: float = 1e-3, fine: int = 8,
                  start_values: dict | None = None) -> EmbeddedRoad:
    """FourPosterRoad (defaults = the car FMUs' embedded road) from 0 to t_end, sampled ``fine``
    times per communication step ``dt``."""
    import fmpy

    n = int(round(t_end / dt))
    if n < 1 or abs(n * dt - t_end) > 1e-9 * max(1.0, t_end):
        raise ValueError(f"t_end {t_end} is not a whole number of steps {dt}")
    res = fmpy.simulate_fmu(str(fmu_path("FourPosterRoad")), start_time=0.0, stop_time=t_end,
                            output_interval=dt / fine, output=list(ROAD_OUTPUTS),
                            start_values=start_values or {})
    if res.size != n * fine + 1:
        raise RuntimeError(f"FourPosterRoad gave {res.size} rows, expected {n * fine + 1}")
    z = np.array([res[f"z_road_{c}"] for c in CORNERS])
    dz = np.array([res[f"dz_road_{c}"] for c in CORNERS])
    return EmbeddedRoad(dt=dt, z=z[:, ::fine], dz=dz[:, ::fine],
                        fine_time=np.asarray(res["time"]), fine_z=z, fine_dz=dz)


def run_car_fmu(model: str, t_end: float, outputs, start_values: dict | None = None,
                dt: float = 1e-3):
    """fmpy.simulate_fmu of a car FMU on its embedded road (communication step = output
    interval = dt); the inputs of CarPlant keep their start values (passive currents)."""
    import fmpy

    return fmpy.simulate_fmu(str(fmu_path(model)), start_time=0.0, stop_time=t_end,
                             output_interval=dt, output=list(outputs),
                             start_values=start_values or {})


def relative_errors(fmu, exudyn: dict, names, static: dict | None = None) -> dict:
    """RMS(FMU - Exudyn) / RMS(Exudyn - static) per FMU output name (static: the signal's value
    at rest, default 0; the tyre forces' design loads make the ratio one of the dynamic part)."""
    from .runner import relative_rms_error

    static = static or {}
    return {n: relative_rms_error(np.asarray(fmu[n]), exudyn[EXUDYN_SIGNAL[n]],
                                  static=static.get(n, 0.0)) for n in names}
