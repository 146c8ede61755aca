"""This project's SSP 1.0 files in fmpy's SSP reader, libcosim, ecos, a Python master over
fmpy's FMU2Slave and the Rust master.

``tests/data/coupled_quarter_cars.json`` (two DoubleWishbone quarter cars and a CvsaDamper in
loops, moving from the first step) is packed by ``suspension-fmu ssp``; every host must load
it, apply its parameter set and connections, and follow the same trajectory as the Rust master
(bit for bit where the host computes the communication points as t_0 + k h, as the Python
master does; to rounding where it counts time otherwise: libcosim in integer nanoseconds,
ecos by adding h).

The SemiActiveRig tests need the models FourPosterRoad, CarPlant, SuspensionController and
SemiActiveCar; they run as soon as the library describes them (``modelDescription/<Model>.xml``),
and then a missing ``fmu/SemiActiveRig.ssp`` or FMU fails them.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

import cosim_loop
import hosts
import ssp_hosts

STEP, STOP = 1e-3, 1.0
STEPS = 1000
RECORD = ["front.travel", "rear.travel", "front.z_road", "rear.z_road", "front.i_valve",
          "valve.current_for_request", "rear.Ks"]
OUTPUTS = ["front.travel", "rear.travel"]


@pytest.fixture(scope="module")
def description(repo_root: Path) -> dict:
    return json.loads((repo_root / "tests" / "data" / "coupled_quarter_cars.json").read_text())


@pytest.fixture(scope="module")
def coupled_ssp(repo_root: Path, fmu_dir: Path, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ssp") / "CoupledQuarterCars.ssp"
    return ssp_hosts.pack(repo_root, repo_root / "tests" / "data" / "coupled_quarter_cars.json", fmu_dir, out)


@pytest.fixture(scope="module")
def rust_jacobi(repo_root: Path, coupled_ssp: Path, tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("rust") / "jacobi.csv"
    return ssp_hosts.run_rust(repo_root, coupled_ssp, STEP, STOP, "jacobi", RECORD, out)


def test_the_package_is_valid_ssp_1_0_and_says_what_the_description_says(coupled_ssp: Path, description: dict):
    # read_ssd validates SystemStructure.ssd, and every .ssv it reads, against fmpy's copy of
    # the SSP 1.0 schema.
    ssd = read_ssd(str(coupled_ssp), validate=True)
    assert ssd.version == "1.0" and ssd.name == description["name"]
    with zipfile.ZipFile(coupled_ssp) as zf:
        names = set(zf.namelist())
    components = ssd.system.elements
    assert [c.name for c in components] == [c["name"] for c in description["components"]]
    for c, expected in zip(components, description["components"]):
        assert c.source in names and c.source.endswith(f"/{expected['fmu']}.fmu"), c.source
        values = {p.name: p.value for b in c.parameterBindings for s in b.parameterValues for p in s.parameters}
        assert values == {k: json.dumps(v) if isinstance(v, bool) else repr(v) if isinstance(v, float) else str(v)
                          for k, v in expected["parameters"].items()}, c.name
        sets = {s.name for b in c.parameterBindings for s in b.parameterValues}
        assert sets == {description["parameter_set"]}
    got = {(k.startElement, k.startConnector, k.endElement, k.endConnector) for k in ssd.system.connections}
    want = {tuple(c["from"].split(".", 1) + c["to"].split(".", 1)) for c in description["connections"]}
    assert got == want


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_a_python_master_over_fmpy_equals_the_rust_master_bit_for_bit(repo_root, coupled_ssp, tmp_path, algorithm):
    rust = ssp_hosts.run_rust(repo_root, coupled_ssp, STEP, STOP, algorithm, RECORD, tmp_path / "rust.csv")
    python = cosim_loop.run(coupled_ssp, STEP, STOP, algorithm, RECORD)
    for name in ["time", *RECORD]:
        np.testing.assert_array_equal(python[name], rust[name], err_msg=name)
    assert np.ptp(rust["front.travel"]) > 0.01, "the system should move by centimetres"


def _agrees_with_the_rust_master(host: dict, rust: dict, name: str, lag: int) -> None:
    np.testing.assert_allclose(host["time"], rust["time"], rtol=0, atol=1e-12)
    for signal in OUTPUTS:
        # Rounding-level differences of the communication times only.
        np.testing.assert_allclose(host[signal], rust[signal], rtol=0, atol=1e-9, err_msg=f"{name}: {signal}")
    # The connections are applied: the front car's road is the rear car's travel. Read after
    # the step to t_k, it is the travel of t_k-1 (the value the step held) in libcosim and the
    # Rust master, and already the travel of t_k in ecos (which reports the value it will set).
    k = len(host["time"])
    np.testing.assert_array_equal(host["front.z_road"][1:], host["rear.travel"][1 - lag:k - lag], err_msg=name)
    np.testing.assert_array_equal(host["rear.z_road"][1:], host["front.travel"][1 - lag:k - lag], err_msg=name)
    # The parameter set reached the FMU.
    assert np.all(host["rear.Ks"] == 30000.0)
    assert np.ptp(host["front.travel"]) > 0.01


def test_the_rust_master_reads_inputs_after_the_step_they_were_held_over(rust_jacobi: dict):
    _agrees_with_the_rust_master(rust_jacobi, rust_jacobi, "Rust", lag=1)


def test_libcosim_loads_and_runs_the_ssp(coupled_ssp: Path, rust_jacobi: dict):
    _agrees_with_the_rust_master(ssp_hosts.run_libcosim(coupled_ssp, STEPS, RECORD), rust_jacobi, "libcosim", lag=1)


def test_ecos_loads_and_runs_the_ssp(coupled_ssp: Path, rust_jacobi: dict, description: dict):
    ecos = ssp_hosts.run_ecos(coupled_ssp, STEP, STEPS, description["parameter_set"], RECORD)
    _agrees_with_the_rust_master(ecos, rust_jacobi, "ecos", lag=0)
    # Integer and Boolean values of the parameter set.
    parameter_set = description["parameter_set"]
    assert ssp_hosts.ecos_value(coupled_ssp, STEP, parameter_set, "get_integer", "front.damper_model") == 1
    assert ssp_hosts.ecos_value(coupled_ssp, STEP, parameter_set, "get_bool", "front.tyre_liftoff") is True


# ------------------------------------------------------------------------------ SemiActiveRig

RIG_MODELS = ("FourPosterRoad", "CarPlant", "SuspensionController", "SemiActiveCar")
RIG_STOP = 12.0
RIG_STEPS = 12000
METRICS = ("f_comfort", "f_handling")


def _rig_models_described(repo_root: Path) -> bool:
    return all((repo_root / "modelDescription" / f"{m}.xml").is_file() for m in RIG_MODELS)


rig = pytest.mark.skipif(
    not _rig_models_described(Path(__file__).resolve().parents[2]),
    reason="the library does not describe FourPosterRoad, CarPlant, SuspensionController and SemiActiveCar yet",
)


@pytest.fixture(scope="module")
def rig_ssp(fmu_dir: Path) -> Path:
    path = fmu_dir / "SemiActiveRig.ssp"
    assert path.is_file(), f"{path} missing: `cargo run --release -- pack` writes it"
    return path


@pytest.fixture(scope="module")
def integrated(fmu_dir: Path) -> dict:
    """f_comfort and f_handling of SemiActiveCar at 12 s, 1 ms, in fmpy."""
    fmu = fmu_dir / "SemiActiveCar.fmu"
    assert fmu.is_file(), f"{fmu} missing"
    out = hosts.run_fmpy(fmu, 1e-3, RIG_STEPS, list(METRICS))
    return {m: out[m][-1] for m in METRICS}


def _within_one_percent(values: dict, integrated: dict, host: str) -> None:
    for m in METRICS:
        assert abs(values[m] - integrated[m]) <= 0.01 * abs(integrated[m]), \
            f"{host}: {m} = {values[m]} vs SemiActiveCar {integrated[m]}"


@rig
@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_semi_active_rig_in_the_rust_master_matches_semi_active_car(repo_root, rig_ssp, integrated, tmp_path,
                                                                    algorithm):
    record = [f"car.{m}" for m in METRICS]
    out = ssp_hosts.run_rust(repo_root, rig_ssp, 1e-3, RIG_STOP, algorithm, record, tmp_path / "rig.csv")
    _within_one_percent({m: out[f"car.{m}"][-1] for m in METRICS}, integrated, f"Rust master ({algorithm})")


@rig
def test_semi_active_rig_in_a_python_master_over_fmpy_matches_semi_active_car(rig_ssp, integrated):
    record = [f"car.{m}" for m in METRICS]
    out = cosim_loop.run(rig_ssp, 1e-3, RIG_STOP, "gauss-seidel", record)
    _within_one_percent({m: out[f"car.{m}"][-1] for m in METRICS}, integrated, "fmpy loop")


@rig
def test_semi_active_rig_in_libcosim_matches_semi_active_car(rig_ssp, integrated):
    record = [f"car.{m}" for m in METRICS]
    out = ssp_hosts.run_libcosim(rig_ssp, RIG_STEPS, record)
    _within_one_percent({m: out[f"car.{m}"][-1] for m in METRICS}, integrated, "libcosim")


@rig
def test_semi_active_rig_in_ecos_matches_semi_active_car(rig_ssp, integrated):
    record = [f"car.{m}" for m in METRICS]
    out = ssp_hosts.run_ecos(rig_ssp, 1e-3, RIG_STEPS, "SemiActiveRig", record)
    _within_one_percent({m: out[f"car.{m}"][-1] for m in METRICS}, integrated, "ecos")
