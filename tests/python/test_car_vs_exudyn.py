"""The CarPlant FMU against the independent Exudyn model of the same car (issue 10, item 8).

CarPlant (through fmpy at its defaults: 1 ms communication step, the engine's RK4 with 1 ms
internal steps) runs with ``damper_model`` 0 (the linear dampers of the mechanism file), the
passive currents of its inputs' start values (no effect on linear dampers) and its embedded road
(the filtered white noise of "Optimization of mechatronic systems: application to a modern car
equipped with a semi-active suspension", 4.2 cm peak). The Exudyn model is
``python/exudyn_reference/full_car.py``, built from ``mechanisms/full_car.json`` (the same model
``bench/car_vs_exudyn.py`` times): 13 bodies, the same joints, coil springs, linear dampers,
anti-roll bars and tyres, generalised-alpha at its validation step (0.25 ms, Newton to 1e-10).

The same road: the FMU evaluates its embedded generator exactly at every RK stage, and Exudyn's
tyre functions evaluate that generator too (``car_fmu.EmbeddedRoad.exact``: the FourPosterRoad
FMU, which plays the same generator, sampled 8 times per millisecond and interpolated by cubic
Hermite polynomials; z and dz are continuous, so that is the generator to ~1e-11 m).

What remains is Exudyn's step error: its difference from the FMU quarters with each halving of
its step (second order on this C1 road), while the FMU's own integration error at 1 ms is 7e-7
of the accelerations.

Errors are RMS(FMU - Exudyn) / RMS(Exudyn signal), the tyre forces' signal being their dynamic
part (force minus static load; with the static load in it the ratio would be ~10x smaller and
say nothing). 4 s of the road: the first 4 s of the 12 s run, past the road's build-up (the
first-order road model's time constant is 0.7 s) and five periods of the slowest body mode
(1.2 Hz); Exudyn needs ~2-5 s per simulated second at 0.25 ms, so the whole module stays near
20 s.

Run:  <venv>/bin/python -m pytest tests/python/test_car_vs_exudyn.py -v -s
"""
from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from exudyn_reference import car_fmu as cf  # noqa: E402
from exudyn_reference import full_car as fc  # noqa: E402

T_END = 4.0
#: the issue's limit for the body accelerations and the tyre forces
RMS_LIMIT = 0.01
#: The car's design loads from its specification (1850 kg, 55 % on the front axle, g = 9.81).
DESIGN_LOAD = {"FL": 4990.8375, "FR": 4990.8375, "RL": 4083.4125, "RR": 4083.4125}
#: Both models solve the static equilibrium of the same file with Newton to round-off (the
#: engine's static solve; Exudyn's SolveStatic to 1e-12); the residual forces are ~1e-8 N.
STATIC_LOAD_TOLERANCE = 1e-6
#: The file's free lengths are rounded to 1e-9 m: 1e-9 m x 250 kN/m tyre stiffness = 2.5e-4 N
#: against the exact design loads.
DESIGN_LOAD_TOLERANCE = 1e-3
SIGNALS = cf.BODY_ACCELERATIONS + cf.TYRE_FORCES + cf.CORNER_ACCELERATIONS
#: What remains at Exudyn's validation step is its step error (measured 0.005-0.0067 % on the
#: exact road); 3x that still fails small modelling differences (2 s, Exudyn's model changed: the rear bar's rate
#: +10 % gives 0.51 % in roll acceleration, one damper +5 % 2.0 % in heave acceleration, one
#: tyre's damping +20 % 1.3 % of its force).
AGREEMENT = 2e-4


@lru_cache(maxsize=None)
def _road():
    return cf.embedded_road(T_END)


@lru_cache(maxsize=None)
def _fmu():
    return cf.run_car_fmu("CarPlant", T_END, SIGNALS, {"damper_model": 0})


@lru_cache(maxsize=None)
def _exudyn():
    road = _road()
    return fc.simulate_full_car(road.exact(), road.time)


@pytest.fixture(scope="module", autouse=True)
def _fmus_present():
    for model in ("CarPlant", "FourPosterRoad"):
        if not cf.fmu_path(model).is_file():
            pytest.fail(f"{cf.fmu_path(model)} is missing: run `cargo run --release -- pack`")


def test_static_wheel_loads_equal():
    """At t = 0 both cars rest in the static equilibrium of the file on the flat start of the
    road: the same four tyre loads, which are the design loads."""
    fmu, ex = _fmu(), _exudyn()
    for c, design in DESIGN_LOAD.items():
        f, e = float(fmu[f"F_tyre_{c}"][0]), float(ex[f"F_tyre_{c}"][0])
        print(f"\n{c}: FMU {f:.9f} N, Exudyn {e:.9f} N, difference {f - e:+.2e} N, "
              f"design {design} N", end="")
        assert f == pytest.approx(e, abs=STATIC_LOAD_TOLERANCE), c
        assert f == pytest.approx(design, abs=DESIGN_LOAD_TOLERANCE), c


def test_body_accelerations_and_tyre_forces_within_one_percent_rms():
    """Heave, pitch and roll accelerations of the chassis and the four vertical tyre forces
    (and, printed, the corner accelerations a_body_*): RMS error below 1 % of the signal's RMS
    on 4 s of the embedded road."""
    road = _road()
    assert np.abs(road.z).max() > 0.01, "the road must excite the car"
    fmu, ex = _fmu(), _exudyn()
    assert np.allclose(fmu["time"], road.time, atol=1e-12)
    static = {n: DESIGN_LOAD[n[-2:]] for n in cf.TYRE_FORCES}
    errors = cf.relative_errors(fmu, ex, SIGNALS, static)
    print(f"\nCarPlant (1 ms) vs Exudyn (generalised-alpha {fc.VALIDATION_STEP * 1e3:g} ms, "
          f"SolveDynamic {ex['wall_time']:.1f} s), {T_END:g} s of the embedded road:")
    for n, e in errors.items():
        rms = np.sqrt(np.mean((ex[cf.EXUDYN_SIGNAL[n]] - static.get(n, 0.0)) ** 2))
        print(f"  {n:20s} {100 * e:.4f} % of RMS {rms:.4g}")
    for n in cf.BODY_ACCELERATIONS + cf.TYRE_FORCES:
        assert errors[n] < RMS_LIMIT, n


def test_the_remaining_difference_is_exudyns_step_error():
    """Every signal agrees within 0.02 % (3x the measured difference), and the difference is
    Exudyn's: over the first second Exudyn at twice its step (0.5 ms) differs from the FMU four
    times as much (second order; the FMU's own integration error is 7e-7)."""
    fmu, ex = _fmu(), _exudyn()
    static = {n: DESIGN_LOAD[n[-2:]] for n in cf.TYRE_FORCES}
    errors = cf.relative_errors(fmu, ex, SIGNALS, static)
    worst = max(errors, key=errors.get)
    assert errors[worst] < AGREEMENT, worst
    road, n = _road(), int(round(1.0 / _road().dt)) + 1
    coarse = fc.simulate_full_car(road.exact(), road.time[:n], h=2 * fc.VALIDATION_STEP)
    first = {k: np.asarray(fmu[k])[:n] for k in SIGNALS}
    fine = {k: np.asarray(ex[k])[:n] for k in fc.SIGNALS}
    ratio = {k: cf.relative_errors(first, coarse, [k])[k] / cf.relative_errors(first, fine, [k])[k]
             for k in cf.BODY_ACCELERATIONS}
    print(f"\nlargest difference {worst} {100 * errors[worst]:.4f} %; first second, Exudyn at "
          f"{2e3 * fc.VALIDATION_STEP:g} ms against {1e3 * fc.VALIDATION_STEP:g} ms: "
          + ", ".join(f"{k} {r:.2f}x" for k, r in ratio.items()))
    for k, r in ratio.items():
        assert 3.5 < r < 4.5, k


def test_exudyns_road_is_the_generators():
    """The road Exudyn's tyres read (cubic Hermite through FourPosterRoad's exact z and dz every
    1/8 ms) is the generator the FMU evaluates at its RK stages: halfway between the samples,
    where the interpolation errs most, FourPosterRoad sampled every 1/16 ms differs from it by
    less than 1e-10 m in height and 1e-8 m/s in rate (the cubic's remainder bound h^4/384 times
    the fourth derivative is ~4e-11 m with the rig filter's 195 rad/s at 4 cm; measured ~1e-11 m
    and ~5e-10 m/s)."""
    roads, fine = _road().exact(), cf.embedded_road(1.0, fine=16)
    t = fine.fine_time[1::2]
    dz_peak = np.abs(fine.fine_dz).max()
    for i, c in enumerate(cf.CORNERS):
        z, dz = np.array([roads[c].scalar(float(tt)) for tt in t]).T
        dev_z = np.abs(z - fine.fine_z[i, 1::2]).max()
        dev_dz = np.abs(dz - fine.fine_dz[i, 1::2]).max()
        print(f"\n{c}: height {dev_z:.1e} m, rate {dev_dz:.1e} m/s of peak {dz_peak:.3g} m/s", end="")
        assert dev_z < 1e-10 and dev_dz < 1e-8, c
    assert dz_peak > 0.1, "the road must move"
