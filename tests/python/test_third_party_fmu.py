"""The Rust FMI host loads a third-party FMI 2.0 Co-Simulation FMU.

fmu-manipulation-toolbox's `fmucontainer` wraps our CvsaDamper in a container FMU whose
binary (`container.so`) is theirs, not ours. `suspension-fmu run` (the Rust host behind the
CLI) must simulate it and agree with fmpy running our own FMU. (fmpy itself is not run on
the container: in one process with the other fmpy tests, the container's `container.so`
crashed; the Rust host runs in a subprocess of its own.)

The damper is quasi-static, so constant inputs would give 501 equal rows: the inputs vary at
every communication point (a triangle of rattle velocity through v = 0 and both end stops, a
current ramp beyond both saturation limits, an alternating force request), and every row is
checked against the independent Python model of the damper (`cvsa_reference.py`, written from
the specification) of the inputs the FMU held in that row.
"""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from fmpy import simulate_fmu

from cvsa_reference import reference

INPUTS = ["rattle_extension", "rattle_velocity", "current", "force_request"]
OUTPUTS = ["force", "current_for_request", "power_dissipated", "current_applied"]
H, STOP = 0.001, 0.5


def _inputs(t):
    """Inputs at the communication points t: every one changes at every step."""
    return {
        "rattle_extension": 0.14 * np.sin(2 * np.pi * 3.0 * t),          # beyond both strokes (0.1 m)
        "rattle_velocity": 1.2 * (2 / np.pi) * np.arcsin(np.sin(2 * np.pi * 4.0 * t)),  # v = 0 at t = 0
        "current": 2.0 * t / STOP,                # 0 .. 2 A (the declared range), beyond 0.3 and 1.6
        "force_request": 2500.0 * np.sin(2 * np.pi * 7.0 * t + 0.4),
    }


def _cli(repo_root: Path) -> Path:
    binary = repo_root / "target" / "release" / "suspension-fmu"
    assert binary.is_file(), f"{binary} missing: ./test.sh builds it with `cargo run --release -- pack`"
    return binary


def test_rust_host_runs_a_container_fmu_built_by_fmu_manipulation_toolbox(repo_root, tmp_path):
    source = repo_root / "fmu" / "CvsaDamper.fmu"
    assert source.is_file(), f"{source} missing: run `cargo run --release -- pack`"
    (tmp_path / "CvsaDamper.fmu").write_bytes(source.read_bytes())
    (tmp_path / "wrapped.csv").write_text("rule;from_fmu;from_port;to_fmu;to_port\nFMU;CvsaDamper.fmu;;;\n")
    fmucontainer = Path(sys.executable).with_name("fmucontainer")
    subprocess.run([str(fmucontainer), "-container", "wrapped.csv:0.001", "-fmu-directory", "."],
                   cwd=tmp_path, check=True, capture_output=True, text=True)
    container = tmp_path / "wrapped.fmu"
    assert container.is_file(), "fmucontainer wrote no FMU"

    t = np.arange(int(round(STOP / H)) + 1) * H
    u = _inputs(t)
    table = tmp_path / "inputs.csv"
    with open(table, "w") as fh:
        fh.write(",".join(["time"] + INPUTS) + "\n")
        for k in range(t.size):
            fh.write(",".join(repr(float(x)) for x in [t[k]] + [u[name][k] for name in INPUTS]) + "\n")

    out = tmp_path / "rust_host.csv"
    args = [str(_cli(repo_root)), "run", str(container), "--stop-time", str(STOP), "--step", str(H),
            "--input", str(table), "--out", str(out)]
    run = subprocess.run(args, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    rust = pd.read_csv(out)
    assert len(rust) == t.size
    np.testing.assert_allclose(rust["time"].to_numpy(), t, rtol=0, atol=1e-12)

    # Row k >= 1 holds the outputs after the step from t_(k-1), with the inputs of t_(k-1)
    # (zero-order hold at the communication points; the outputs are direct feedthrough).
    held = {name: u[name][:-1] for name in INPUTS}
    expected = reference(held["rattle_extension"], held["rattle_velocity"], held["current"],
                         held["force_request"])
    for name in OUTPUTS:
        np.testing.assert_allclose(rust[name].to_numpy()[1:], expected[name], rtol=1e-9, atol=1e-9,
                                   err_msg=f"{name}: container FMU in the Rust host vs the Python model")
    # The rows differ: what they cover.
    force = rust["force"].to_numpy()[1:]
    assert np.unique(force).size == force.size, "every row has its own force"
    assert (held["rattle_extension"] > 0.1).any() and (held["rattle_extension"] < -0.1).any()
    applied = rust["current_applied"].to_numpy()[1:]
    assert applied.min() == 0.3 and applied.max() == 1.6 and ((applied > 0.3) & (applied < 1.6)).any()
    requested = rust["current_for_request"].to_numpy()[1:]
    dissipative = held["force_request"] * held["rattle_velocity"] > 0
    assert dissipative.any() and (~dissipative).any()
    assert np.all(requested[~dissipative] == 0.3)
    assert ((requested[dissipative] > 0.3) & (requested[dissipative] < 1.6)).any()

    # fmpy running our FMU directly on the same inputs gives the same rows.
    signal = np.zeros(t.size, dtype=[("time", float)] + [(name, float) for name in INPUTS])
    signal["time"] = t
    for name in INPUTS:
        signal[name] = u[name]
    direct = simulate_fmu(str(source), stop_time=STOP, step_size=H, output_interval=H, input=signal,
                          output=OUTPUTS)
    assert len(direct) == t.size
    for name in OUTPUTS:
        np.testing.assert_allclose(rust[name].to_numpy()[1:], direct[name][1:], rtol=1e-12, atol=1e-12,
                                   err_msg=f"{name}: container in the Rust host vs fmpy on our FMU")
