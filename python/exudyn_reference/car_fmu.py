"""The project's car FMUs next to the Exudyn full car: the road both see, and fmpy runs.

The car FMUs (``CarPlant``, ``SemiActiveCar``) drive their four posts with the rig's embedded
road generator (the filtered white noise of "Optimization of mechatronic systems: application to
a modern car equipped with a semi-active suspension"), which the ``FourPosterRoad`` FMU also
plays with the same defaults. Inside a communication step from t_k the car holds the road as
its Taylor polynomial at t_k, z_k + dz_k tau + 1/2 ddz_k tau^2, with the generator's exact
height, rate and curvature at t_k (on the noise interval that holds the step, whose curvature
jumps at every node).

For the Exudyn model to see exactly that road, ``embedded_road`` samples FourPosterRoad ``fine``
times per communication step (its outputs are the generator's exact z and dz, both continuous)
and recovers each step's curvature ddz_k from the rate samples inside the step (a polynomial
fit over the step, whose solution is analytic between nodes: accurate to ~1e-9 of ddz);
``HeldRoad`` then evaluates the same piecewise-quadratic road in the tyre user functions.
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
    ddz: np.ndarray
    fine_time: np.ndarray
    fine_z: np.ndarray
    fine_dz: np.ndarray

    @property
    def time(self) -> np.ndarray:
        return np.arange(self.z.shape[1]) * self.dt

    def held(self) -> dict:
        """corner -> HeldRoad (the FMUs' road hold)."""
        return {c: HeldRoad(self.dt, self.z[i], self.dz[i], self.ddz[i])
                for i, c in enumerate(CORNERS)}

    def exact(self) -> dict:
        """corner -> the generator's road itself: cubic Hermite interpolation of the fine samples
        (continuous in z and dz like the generator, whose curvature jumps only at the steps'
        nodes, which are samples: within ~1e-12 m of it)."""
        from .road import HermiteRoad

        return {c: HermiteRoad(self.fine_time, self.fine_z[i], self.fine_dz[i], name=c)
                for i, c in enumerate(CORNERS)}


def embedded_road(t_end: float, dt: float = 1e-3, fine: int = 8, degree: int = 6,
                  start_values: dict | None = None) -> EmbeddedRoad:
    """FourPosterRoad (defaults = the car FMUs' embedded road) from 0 to t_end, sampled ``fine``
    times per communication step ``dt``; z, dz at every t_k and the curvature ddz_k at the start
    of each step from a least-squares polynomial of ``degree`` through the step's rate samples."""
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
    s = np.arange(fine + 1) / fine
    vandermonde = np.vander(s, degree + 1, increasing=True)
    fit = np.linalg.pinv(vandermonde)[1]            # d/ds of the fit at s = 0
    ddz = np.zeros((4, n + 1))
    for i in range(4):
        steps = np.lib.stride_tricks.sliding_window_view(dz[i], fine + 1)[::fine]
        ddz[i, :n] = steps @ fit / dt
    ddz[:, n] = ddz[:, n - 1]
    return EmbeddedRoad(dt=dt, z=z[:, ::fine], dz=dz[:, ::fine], ddz=ddz,
                        fine_time=np.asarray(res["time"]), fine_z=z, fine_dz=dz)


class HeldRoad:
    """A road as a car FMU holds it over the communication steps: on (t_k, t_k + dt] the Taylor
    polynomial at t_k. ``scalar(t) -> (z, dz)`` for the Exudyn tyre user functions, which are
    evaluated at the end of each Exudyn step (steps dividing dt): t = t_k + dt belongs to step k,
    as the last stage of the FMU's step does."""

    def __init__(self, dt: float, z, dz, ddz):
        self.dt = float(dt)
        self._z, self._dz, self._ddz = (np.asarray(a, float).tolist() for a in (z, dz, ddz))
        self._last = len(self._z) - 1

    def scalar(self, t: float):
        k = min(max(int(np.ceil(t / self.dt - 1e-6)) - 1, 0), self._last)
        tau = t - k * self.dt
        c = self._ddz[k]
        return self._z[k] + tau * (self._dz[k] + 0.5 * tau * c), self._dz[k] + tau * c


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
