"""Every FMU in fmu/ against the FMI 2.0 standard and four host programs.

fmpy (validation + simulate_fmu), libcosim (libcosimpy), ecos (ecospy) and the
fmu-manipulation-toolbox checker.  The three simulating hosts run the same
co-simulation (same start values, step size and per-step inputs); see hosts.py
for how the sample rows line up with the inputs.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import xmlschema
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import fmpy

import hosts

FMPY_DIR = Path(fmpy.__file__).resolve().parent
FMI2_XSD = FMPY_DIR / "schema" / "fmi2" / "fmi2ModelDescription.xsd"

# Parameters each model's cross-host run sets away from their defaults, so that
# the hosts' start-value paths are exercised too.
PARAMETER_START_VALUES = {
    "CvsaDamper": {"knee_force_soft": 450.0, "compression_ratio": 0.6, "end_stop_stiffness": 4.0e5},
}

ALLOWED_SO_DEPENDENCIES = ("linux-vdso", "libc.so", "libm.so", "libgcc_s.so", "libpthread.so", "libdl.so",
                           "ld-linux", "librt.so")


def test_fmus_exist(fmu_paths):
    """Fails (instead of skipping everything) when `pack` wrote no FMU."""
    assert fmu_paths, "no FMU in fmu/"


# ----------------------------------------------------------------------------- static checks


def test_zip_layout(fmu_path: Path):
    md = read_model_description(str(fmu_path))
    mid = md.coSimulation.modelIdentifier
    assert mid == fmu_path.stem, f"modelIdentifier {mid!r} differs from the file name {fmu_path.name}"
    with zipfile.ZipFile(fmu_path) as zf:
        assert zf.testzip() is None
        names = set(zf.namelist())
    for required in ("modelDescription.xml", f"binaries/linux64/{mid}.so", "documentation/index.html"):
        assert required in names, f"{fmu_path.name} lacks {required}; it has {sorted(names)}"
    assert not any("\\" in n for n in names)


def test_fmpy_validate_fmu(fmu_path: Path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "fmpy.validation.validate_fmu:\n" + "\n".join(problems)
    read_model_description(str(fmu_path), validate=True)


def test_xsd_schema(fmu_path: Path):
    schema = xmlschema.XMLSchema(str(FMI2_XSD))
    with zipfile.ZipFile(fmu_path) as zf:
        xml = zf.read("modelDescription.xml")
    errors = [f"{e.reason} (at {e.path})" for e in schema.iter_errors(xml.decode("utf-8"))]
    assert errors == [], "modelDescription.xml vs fmi2ModelDescription.xsd:\n" + "\n".join(errors)


def _fmutool() -> list[str]:
    exe = Path(sys.executable).parent / "fmutool"
    if exe.exists():
        return [str(exe)]
    found = shutil.which("fmutool")
    assert found, "fmutool (fmu-manipulation-toolbox) is not installed"
    return [found]


def test_fmutool_check(fmu_path: Path):
    proc = subprocess.run(_fmutool() + ["-input", str(fmu_path), "-check"], capture_output=True, text=True,
                          timeout=300)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"fmutool -check exited {proc.returncode}:\n{log}"
    # fmutool logs "ERROR" lines for every violation and a final "-check: N error(s) found."
    bad = [ln for ln in log.splitlines() if re.search(r"\bERROR\b|error\(s\) found|does not validate", ln)]
    assert not bad, "fmutool -check reported:\n" + "\n".join(bad) + "\n--- full log ---\n" + log
    assert "seems to be compliant with FMI-2.0" in log, log


def test_so_dependencies(fmu_path: Path, tmp_path: Path):
    mid = read_model_description(str(fmu_path)).coSimulation.modelIdentifier
    with zipfile.ZipFile(fmu_path) as zf:
        so = Path(zf.extract(f"binaries/linux64/{mid}.so", tmp_path))
    out = subprocess.run(["ldd", str(so)], capture_output=True, text=True, check=True).stdout
    libs = [ln.strip().split()[0] for ln in out.splitlines() if ln.strip()]
    assert "not found" not in out, out
    foreign = [lib for lib in libs if not any(lib.startswith(a) or f"/{a}" in lib for a in ALLOWED_SO_DEPENDENCIES)]
    assert not foreign, f"{so.name} links non-system libraries {foreign}:\n{out}"


# ----------------------------------------------------------------------------- simulation


def test_fmpy_default_experiment(fmu_path: Path):
    start, stop, step = hosts.default_step(fmu_path)
    res = simulate_fmu(str(fmu_path), validate=True)
    t = res["time"]
    assert math.isclose(t[0], start, abs_tol=1e-12) and math.isclose(t[-1], stop, rel_tol=1e-9, abs_tol=1e-12)
    for name in res.dtype.names:
        assert np.all(np.isfinite(res[name])), f"{name} is not finite"


def _inputs_and_parameters(fmu_path: Path, n_steps: int, step: float):
    """Smooth, distinct signals on every Real input (3 x nominal around the start
    value, kept within min/max) and all Real parameters' start values."""
    md = read_model_description(str(fmu_path))
    t = np.arange(n_steps + 1) * step
    duration = max(n_steps * step, step)
    inputs, params = {}, {}
    for j, v in enumerate(v for v in md.modelVariables if v.causality == "input" and v.type == "Real"):
        start = float(v.start) if v.start is not None else 0.0
        nominal = float(v.nominal) if v.nominal is not None else 1.0
        sig = start + 3.0 * nominal * np.sin(2 * np.pi * (1.0 + 0.37 * j) * t / duration + 0.5 * j)
        lo = float(v.min) if v.min is not None else -np.inf
        hi = float(v.max) if v.max is not None else np.inf
        inputs[v.name] = np.clip(sig, lo, hi)
    for v in md.modelVariables:
        if v.causality == "parameter" and v.type == "Real" and v.start is not None:
            params[v.name] = float(v.start)
    params.update(PARAMETER_START_VALUES.get(fmu_path.stem, {}))
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    return inputs, params, outputs


@pytest.fixture(scope="module")
def _fmpy_reference_cache():
    return {}


def _reference(fmu_path: Path, cache: dict):
    if fmu_path not in cache:
        start, stop, step = hosts.default_step(fmu_path)
        n = int(round((stop - start) / step))
        inputs, params, outputs = _inputs_and_parameters(fmu_path, n, step)
        ref = hosts.run_fmpy(fmu_path, step, n, outputs + list(inputs), params, inputs)
        cache[fmu_path] = (step, n, inputs, params, outputs, ref)
    return cache[fmu_path]


def test_fmpy_applies_inputs_before_dostep(fmu_path: Path, _fmpy_reference_cache):
    """Documents fmpy's CS timing: the input value read back at row k >= 1 is the
    one set at t_{k-1} (before the doStep that ended at t_k); row 0 has inputs[0]."""
    step, n, inputs, params, outputs, ref = _reference(fmu_path, _fmpy_reference_cache)
    assert len(ref["time"]) == n + 1
    np.testing.assert_allclose(ref["time"], np.arange(n + 1) * step, rtol=0, atol=1e-12)
    for name, u in inputs.items():
        np.testing.assert_array_equal(ref[name][0], u[0])
        np.testing.assert_array_equal(ref[name][1:], u[:-1], err_msg=f"{name}: fmpy input timing")


# Relative agreement with fmpy.  libcosim counts time in integer nanoseconds, so its
# communication points equal fmpy's to an ulp.  ecos adds the step to its clock, which
# drifts from k h by 1e-13 s over 2000 steps; the road hold's curvature estimate (from the
# sampled rates and their times) then differs at 1e-13, and DoubleWishbone's end-stop
# impact at 1.46 s under the 3 x nominal test inputs (tyre 82 kN, damper -69 kN) amplifies
# that to 3e-9 of the peak force.
HOST_RTOL = {"libcosim": 1e-9, "ecos": 1e-8}


@pytest.mark.parametrize("host", ["libcosim", "ecos"])
def test_host_matches_fmpy(fmu_path: Path, host: str, _fmpy_reference_cache):
    step, n, inputs, params, outputs, ref = _reference(fmu_path, _fmpy_reference_cache)
    res = hosts.HOSTS[host](fmu_path, step, n, outputs, params, inputs)
    assert len(res["time"]) == n + 1, f"{host} returned {len(res['time'])} rows, expected {n + 1}"
    np.testing.assert_allclose(res["time"], ref["time"], rtol=0, atol=1e-9, err_msg=f"{host} sample times")
    mv = hosts.variables(fmu_path)
    for name in outputs:
        r, h = ref[name], res[name]
        assert np.all(np.isfinite(h)), f"{host}: {name} not finite"
        # Absolute floor: 1e-9 of the larger of the signal's peak and the variable's
        # nominal (1 if none).  Outputs that are pure round-off (e.g. a constraint
        # residual of 1e-11) differ between hosts at 1e-15 because fmpy's step sizes
        # (t_{k+1} - t_k in floating point) differ from libcosim's/ecos' by ulps.
        # A residual of round-off size (the car's 1e-11 m, nominal 1e-10) also differs at
        # 1e-15 whatever its nominal: hence the absolute floor of 1e-14 (SI units).
        nominal = abs(float(mv[name].nominal)) if mv[name].nominal is not None else 1.0
        scale = max(float(np.max(np.abs(r))), nominal)
        np.testing.assert_allclose(h, r, rtol=HOST_RTOL[host], atol=HOST_RTOL[host] * scale + 1e-14,
                                   err_msg=f"{host} vs fmpy, output {name} (row k = after doStep k)")
