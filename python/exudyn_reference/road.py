"""Road inputs of the quarter-car comparisons (``ROAD_CASES``) as time functions.

* ``static``: z = 0
* ``step``: 5 cm half-cosine step, z = 0.05 (1 - cos(pi (t - 0.5) / 0.05)) / 2 for
  0.5 <= t < 0.55, 0 before, 0.05 after (the road of ``mechanisms/double_a_arm.json``)
* ``sine_1Hz``, ``sine_10Hz``: z = 0.02 sin(2 pi f t) for t >= 0 (zero height, nonzero rate at 0)
* ``iso_C``: ISO 8608 class C at 20 m/s, below

Every road is a callable object ``road(t) -> (z, dz)`` that works on scalars and
numpy arrays; ``dz`` is the analytic time derivative (not a finite difference).

ISO 8608 by harmonic superposition:

    z(x) = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k x + phi_k),  x = v t
    Gd(n) = Gd(n0) (n/n0)^-w,  n_k = k dn,  dn = 1/L_road,  n_k in [0.011, 2.83]
    phi_k ~ U(0, 2 pi) from numpy.random.default_rng(8608), drawn in order of
    increasing k for the in-band n_k only, via ``rng.uniform(0, 2 pi, N)``.

Choices fixed here (documented so the FMU side can
reproduce the signal if it wants to; the tests pass the signal as an FMU input
so they do not depend on it):

* L_road = v * 12 s = 240 m, independent of the simulated duration, so that a
  5 s run sees the first 5 s of the same 12 s road.
* half-cosine fade-in  s(t) = (1 - cos(pi t / T_f)) / 2  for t < T_f = 1 s,
  multiplied onto the road: z(t) = s(t) z_raw(t), dz = s dz_raw + ds z_raw.
* the resulting class C, 20 m/s signal over 12 s has RMS 1.515 cm (expected for
  class C: 1.52 cm), max +4.27 cm, min -4.58 cm (the extremes depend on how the phases are
  drawn; the published recipe does not fix that).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "StaticRoad", "StepRoad", "SineRoad", "IsoRoad", "make_road", "ROAD_CASES",
    "road_table",
]


def _asarray(t):
    return np.asarray(t, dtype=float)


class _Road:
    name = "road"

    def __call__(self, t):
        raise NotImplementedError

    def scalar(self, t: float):
        """Fast scalar evaluation (used inside Exudyn user functions)."""
        z, dz = self(np.float64(t))
        return float(z), float(dz)


@dataclass
class StaticRoad(_Road):
    name: str = "static"

    def __call__(self, t):
        t = _asarray(t)
        return np.zeros_like(t), np.zeros_like(t)

    def scalar(self, t):
        return 0.0, 0.0


@dataclass
class StepRoad(_Road):
    """f = h s(t), half-cosine rise from t0 to t0 + tr."""
    height: float = 0.05
    t0: float = 0.5
    rise: float = 0.05
    name: str = "step"

    def __call__(self, t):
        t = _asarray(t)
        tau = np.clip((t - self.t0) / self.rise, 0.0, 1.0)
        inside = (t >= self.t0) & (t < self.t0 + self.rise)
        z = self.height * 0.5 * (1.0 - np.cos(np.pi * tau))
        dz = np.where(inside, self.height * 0.5 * np.pi / self.rise * np.sin(np.pi * tau), 0.0)
        return z, dz

    def scalar(self, t):
        if t < self.t0:
            return 0.0, 0.0
        if t >= self.t0 + self.rise:
            return self.height, 0.0
        tau = (t - self.t0) / self.rise
        return (self.height * 0.5 * (1.0 - math.cos(math.pi * tau)),
                self.height * 0.5 * math.pi / self.rise * math.sin(math.pi * tau))


@dataclass
class SineRoad(_Road):
    """f = A sin(2 pi f t) for t >= 0 (zero displacement, nonzero velocity at t=0)."""
    amplitude: float = 0.02
    frequency: float = 1.0
    name: str = "sine"

    def __call__(self, t):
        t = _asarray(t)
        w = 2.0 * np.pi * self.frequency
        on = t >= 0.0
        return (np.where(on, self.amplitude * np.sin(w * t), 0.0),
                np.where(on, self.amplitude * w * np.cos(w * t), 0.0))

    def scalar(self, t):
        if t < 0.0:
            return 0.0, 0.0
        w = 2.0 * math.pi * self.frequency
        return self.amplitude * math.sin(w * t), self.amplitude * w * math.cos(w * t)


@dataclass
class IsoRoad(_Road):
    """ISO 8608 harmonic-superposition road (see module docstring)."""
    Gd_n0: float = 256e-6       # class C [m^3]
    n0: float = 0.1             # [cycles/m]
    waviness: float = 2.0
    speed: float = 20.0         # [m/s]
    n_min: float = 0.011
    n_max: float = 2.83
    road_length: float = 240.0  # [m]  dn = 1/road_length
    seed: int = 8608
    fade_in: float = 1.0        # [s]
    name: str = "iso_C"
    n: np.ndarray = field(init=False, repr=False)
    amp: np.ndarray = field(init=False, repr=False)
    phi: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        dn = 1.0 / self.road_length
        k = np.arange(1, int(math.floor(self.n_max / dn)) + 2)
        n = k * dn
        n = n[(n >= self.n_min) & (n <= self.n_max)]
        rng = np.random.default_rng(self.seed)
        self.phi = rng.uniform(0.0, 2.0 * np.pi, size=n.size)
        self.n = n
        self.amp = np.sqrt(2.0 * self.Gd_n0 * (n / self.n0) ** (-self.waviness) * dn)
        self._omega = 2.0 * np.pi * n * self.speed  # temporal circular frequencies

    def raw(self, t):
        """Un-faded road (z, dz) for array t (chunked to bound memory)."""
        t = np.atleast_1d(_asarray(t)).ravel()
        z = np.empty_like(t)
        dz = np.empty_like(t)
        chunk = 2000
        for i in range(0, t.size, chunk):
            arg = np.outer(t[i:i + chunk], self._omega) + self.phi
            z[i:i + chunk] = np.cos(arg) @ self.amp
            dz[i:i + chunk] = -np.sin(arg) @ (self.amp * self._omega)
        return z, dz

    def __call__(self, t):
        t_in = _asarray(t)
        z, dz = self.raw(t_in)
        tt = np.atleast_1d(t_in).ravel()
        Tf = self.fade_in
        if Tf > 0:
            inside = tt < Tf
            s = np.where(inside, 0.5 * (1.0 - np.cos(np.pi * np.clip(tt, 0, Tf) / Tf)), 1.0)
            ds = np.where(inside & (tt >= 0), 0.5 * np.pi / Tf * np.sin(np.pi * np.clip(tt, 0, Tf) / Tf), 0.0)
            s = np.where(tt < 0, 0.0, s)
            dz = s * dz + ds * z
            z = s * z
        return z.reshape(t_in.shape), dz.reshape(t_in.shape)

    def scalar(self, t):
        arg = self._omega * t + self.phi
        z = float(np.dot(self.amp, np.cos(arg)))
        dz = float(-np.dot(self.amp * self._omega, np.sin(arg)))
        Tf = self.fade_in
        if t < 0:
            return 0.0, 0.0
        if Tf > 0 and t < Tf:
            s = 0.5 * (1.0 - math.cos(math.pi * t / Tf))
            ds = 0.5 * math.pi / Tf * math.sin(math.pi * t / Tf)
            return s * z, s * dz + ds * z
        return z, dz


class TabulatedRoad(_Road):
    """Road from samples; (z, dz) evaluated by hold rule between samples.

    ``hold='linear'``: z linearly interpolated (what fmpy feeds an FMU at its
    communication points), dz linearly interpolated.
    ``hold='zoh'``: z, dz held at the last sample (what an FMU sees *inside* a
    communication step if it keeps inputs constant).
    ``hold='foh_dz'``: z(t) = z_k + dz_k (t - t_k), dz = dz_k (an FMU that
    extrapolates z_road with the dz_road input inside the step).
    """

    def __init__(self, t, z, dz, hold="linear", name="tabulated"):
        self.t = np.asarray(t, float)
        self.z = np.asarray(z, float)
        self.dz = np.asarray(dz, float)
        self.hold = hold
        self.name = name
        self._dt = float(self.t[1] - self.t[0])

    def _idx(self, t):
        k = np.floor((np.asarray(t, float) - self.t[0]) / self._dt + 1e-9).astype(int)
        return np.clip(k, 0, self.t.size - 1)

    def __call__(self, t):
        t = _asarray(t)
        if self.hold == "linear":
            return np.interp(t, self.t, self.z), np.interp(t, self.t, self.dz)
        k = self._idx(t)
        if self.hold == "zoh":
            return self.z[k], self.dz[k]
        if self.hold == "foh_dz":
            return self.z[k] + self.dz[k] * (t - self.t[k]), self.dz[k]
        raise ValueError(self.hold)

    def scalar(self, t):
        z, dz = self(np.float64(t))
        return float(z), float(dz)


class HermiteRoad(_Road):
    """Cubic Hermite interpolation of (z, dz) samples on a uniform time grid.

    Cheap scalar evaluation for the Exudyn user functions (the analytic ISO
    road costs 677 cosines per call). ``HermiteRoad(t, z, dz)`` interpolates a
    table (the full car's road inputs); ``HermiteRoad.sampled(road, t_end, dt)``
    samples another road every ``dt`` seconds: with dt = 1 ms the ISO class C
    road is reproduced to ~1e-8 m, far below the comparison tolerance (the
    quarter-car speed benchmark). Before the first sample the road holds it;
    after the last interval the last interval's cubic is continued.
    """

    def __init__(self, t, z, dz, name="table"):
        t = np.asarray(t, float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError("a road table needs at least two samples")
        dt = (t[-1] - t[0]) / (t.size - 1)
        if not dt > 0 or np.abs(np.diff(t) - dt).max() > 1e-9 * max(1.0, abs(t[-1])):
            raise ValueError("road table times must be uniformly spaced and increasing")
        self.t0 = float(t[0])
        self.dt = float(dt)
        self.z = np.asarray(z, float)
        self.dz = np.asarray(dz, float)
        if self.z.shape != t.shape or self.dz.shape != t.shape:
            raise ValueError("road table: time, z and dz must have the same length")
        self._zl = self.z.tolist()
        self._dzl = self.dz.tolist()
        self._n = t.size - 1
        self.name = name

    @classmethod
    def sampled(cls, road, t_end, dt=1e-3):
        n = int(round(t_end / dt))
        tt = np.arange(n + 2) * dt
        z, dz = road(tt)
        return cls(tt, z, dz, name=getattr(road, "name", "road") + "_hermite")

    def scalar(self, t):
        h = self.dt
        x = (t - self.t0) / h
        k = int(x)
        if x < 0.0:
            return self._zl[0], self._dzl[0]
        if k >= self._n:
            k = self._n - 1
        s = x - k
        z0, z1, d0, d1 = self._zl[k], self._zl[k + 1], self._dzl[k] * h, self._dzl[k + 1] * h
        s2 = s * s
        s3 = s2 * s
        z = (2 * s3 - 3 * s2 + 1) * z0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * z1 + (s3 - s2) * d1
        dz = ((6 * s2 - 6 * s) * z0 + (3 * s2 - 4 * s + 1) * d0 + (-6 * s2 + 6 * s) * z1
              + (3 * s2 - 2 * s) * d1) / h
        return z, dz

    def __call__(self, t):
        t = _asarray(t)
        f = np.vectorize(self.scalar, otypes=[float, float])
        return f(t)


ROAD_CASES = ("static", "step", "sine_1Hz", "sine_10Hz", "iso_C")


def make_road(case: str) -> _Road:
    """Road object for one of ``ROAD_CASES``."""
    if case == "static":
        return StaticRoad()
    if case == "step":
        return StepRoad()
    if case == "sine_1Hz":
        return SineRoad(0.02, 1.0, name="sine_1Hz")
    if case == "sine_10Hz":
        return SineRoad(0.02, 10.0, name="sine_10Hz")
    if case == "iso_C":
        return IsoRoad()
    raise ValueError(f"unknown road case {case!r}; known: {ROAD_CASES}")


def road_table(road, t_end: float, dt: float = 1e-3):
    """Structured numpy array (time, z_road, dz_road) as fmpy's ``input=``."""
    n = int(round(t_end / dt))
    t = np.arange(n + 1) * dt
    z, dz = road(t)
    arr = np.zeros(t.size, dtype=[("time", np.float64), ("z_road", np.float64),
                                   ("dz_road", np.float64)])
    arr["time"], arr["z_road"], arr["dz_road"] = t, z, dz
    return arr
