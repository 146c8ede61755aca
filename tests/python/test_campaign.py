"""The optimisation layer beyond the Rust threads.

- A Dask LocalCluster of two worker processes (fmpy in each) gives the very evaluations of the
  Rust thread pool for the same problem: a design of experiments and a GA + Nelder-Mead run,
  every design and every measure bit for bit.
- A worker killed in the middle of a batch loses no result: its designs run again elsewhere.
- An FMU this project did not write (a container built by fmu-manipulation-toolbox, whose
  binary is theirs) is optimised by variable name, and fmpy confirms the optimum.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest
from fmpy import simulate_fmu

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from suspension_fmu import campaign  # noqa: E402

BINARY = ROOT / "target" / "release" / "suspension-fmu"


def _problem(tmp_path: Path, fmu: Path, stop: float, algorithm: str) -> Path:
    """The ride problem shared with tests/optimize_fmu.rs, with its [algorithm] lines."""
    text = (ROOT / "tests" / "data" / "optimize_ride.toml").read_text()
    text = text.replace("@FMU@", str(fmu)).replace("@STOP@", str(stop)) + algorithm + "\n"
    path = tmp_path / "ride.toml"
    path.write_text(text)
    return path


def _rust(problem: Path, out: Path) -> pd.DataFrame:
    assert BINARY.is_file(), f"{BINARY} missing: ./test.sh builds it"
    run = subprocess.run([str(BINARY), "optimize", str(problem), "--threads", "2", "--quiet", "--out", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return pd.read_csv(out / "ride_evaluations.csv")


def _same(rust: pd.DataFrame, dask: pd.DataFrame) -> None:
    assert len(rust) == len(dask) > 0
    assert (dask["status"] == "ok").all(), dask["message"].tolist()
    for column in rust.columns:
        if column != "wall_s":
            pd.testing.assert_series_equal(rust[column], dask[column], check_exact=True, obj=column)


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        yield c


@pytest.mark.parametrize("algorithm", [
    'method = "doe"\nsamples = 10',
    'method = "ga+nm"\npopulation = 8\ngenerations = 3\nnm_starts = 2\nnm_evaluations = 10',
], ids=["doe", "ga+nm"])
def test_the_dask_cluster_gives_the_evaluations_of_the_rust_threads(client, fmu_dir, tmp_path, algorithm):
    problem = _problem(tmp_path, fmu_dir / "DoubleWishbone.fmu", 0.3, algorithm)
    rust = _rust(problem, tmp_path / "rust")
    code = campaign.run(problem, client, BINARY, ["--quiet"], tmp_path / "dask")
    assert code == 0
    _same(rust, pd.read_csv(tmp_path / "dask" / "ride_evaluations.csv"))


def test_a_worker_that_dies_mid_batch_loses_no_result(client, fmu_dir, tmp_path, monkeypatch):
    problem = _problem(tmp_path, fmu_dir / "DoubleWishbone.fmu", 1.5, 'method = "doe"\nsamples = 15')
    rust = _rust(problem, tmp_path / "rust")
    killed = {}
    original = campaign.evaluate_batch

    def batch_with_a_death(c, *args, **kwargs):
        pids = sorted(c.run(os.getpid).values())
        victim = pids[0]

        def kill_after_two_results():
            # As soon as two designs of the batch are done, the first worker dies.
            while sum(k.startswith("eval-") for keys in c.has_what().values() for k in keys) < 2:
                time.sleep(0.02)
            killed["pid"] = victim
            killed["at"] = time.monotonic()
            os.kill(victim, signal.SIGKILL)

        killer = threading.Thread(target=kill_after_two_results)
        started = time.monotonic()
        killer.start()
        outcomes = original(c, *args, **kwargs)
        killer.join()
        killed["batch"] = (started, time.monotonic())
        return outcomes

    monkeypatch.setattr(campaign, "evaluate_batch", batch_with_a_death)
    assert campaign.run(problem, client, BINARY, ["--quiet"], tmp_path / "dask") == 0
    started, ended = killed["batch"]
    assert started < killed["at"] < ended, "the worker died after the batch had ended"
    client.wait_for_workers(2, timeout=60)
    assert killed["pid"] not in client.run(os.getpid).values()
    _same(rust, pd.read_csv(tmp_path / "dask" / "ride_evaluations.csv"))


def test_an_fmu_built_by_fmu_manipulation_toolbox_is_optimised_by_name(fmu_dir, tmp_path):
    source = fmu_dir / "CvsaDamper.fmu"
    (tmp_path / "CvsaDamper.fmu").write_bytes(source.read_bytes())
    (tmp_path / "wrapped.csv").write_text("rule;from_fmu;from_port;to_fmu;to_port\nFMU;CvsaDamper.fmu;;;\n")
    fmucontainer = Path(sys.executable).with_name("fmucontainer")
    subprocess.run([str(fmucontainer), "-container", "wrapped.csv:0.001", "-fmu-directory", ".", "-auto-parameter"],
                   cwd=tmp_path, check=True, capture_output=True, text=True)
    container = tmp_path / "wrapped.fmu"
    # The least dissipative high-speed slope whose rebound force at 0.8 m/s (valve open)
    # reaches 900 N: power and force grow with the slope, so the optimum is on the constraint.
    target = 900.0
    (tmp_path / "slope.toml").write_text(f"""fmu = "{container}"
stop_time = 0.05
step = 0.001
[start_values]
rattle_velocity = 0.8
current = 0.3
[[design]]
name = "cvsadamper.slope_soft"
lower = 100.0
upper = 3000.0
standard = 2000.0
[objective]
minimize = "power_dissipated"
[[constraint]]
measure = "force"
lower = {target}
[algorithm]
method = "slsqp"
budget = 80
fd_step = 1e-6
tolerance = 1e-12
""")
    run = subprocess.run([str(BINARY), "optimize", str(tmp_path / "slope.toml"), "--quiet", "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    best = json.loads((tmp_path / "slope_best.json").read_text())["best"]
    slope = best["design"]["cvsadamper.slope_soft"]
    assert best["feasible"] and best["status"] == "ok"
    # fmpy on the original FMU, by the original name: the optimum's force is the target.
    direct = simulate_fmu(str(source), stop_time=0.05, output_interval=0.001,
                          start_values={"rattle_velocity": 0.8, "current": 0.3, "slope_soft": slope})
    assert abs(direct["force"][-1] - target) < 1e-3 * target, (slope, direct["force"][-1])
    softer = simulate_fmu(str(source), stop_time=0.05, output_interval=0.001,
                          start_values={"rattle_velocity": 0.8, "current": 0.3, "slope_soft": 0.99 * slope})
    assert softer["force"][-1] < target
