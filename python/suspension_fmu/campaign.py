"""Run an optimisation, a design of experiments or a Monte-Carlo study on a Dask cluster.

    python -m suspension_fmu.campaign problem.toml --scheduler tcp://HOST:8786
    python -m suspension_fmu.campaign problem.toml --local 2              # a LocalCluster
    python -m suspension_fmu.campaign problem.toml --scheduler ... --method doe --samples 200
    python -m suspension_fmu.campaign problem.toml --scheduler ... \\
        --method monte-carlo --seeds 1-50 --seed-variable road_seed

The algorithm runs in the Rust command line (`suspension-fmu optimize PROBLEM --evaluator
stdio`), which writes the same files as with its threads (results/<name>_evaluations.csv,
_best.json, the PNGs); each batch it asks for becomes one Dask task per design, evaluated by
fmpy on the workers (suspension_fmu.evaluate). The FMU's bytes are scattered to every worker,
so workers on other machines need no shared file system. A worker that dies mid-batch loses
nothing: the scheduler runs its tasks again on the other workers (`retries` more times).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from .evaluate import evaluate_case

REPO_ROOT = Path(__file__).resolve().parents[2]


def default_binary() -> Path:
    return REPO_ROOT / "target" / "release" / "suspension-fmu"


def evaluate_batch(client, shared: dict, cases: list[dict], inputs: dict, batch_id: int,
                   retries: int = 3) -> list[dict]:
    """Every case of a batch as one task (`eval-<batch>-<k>`); outcomes in case order.

    `shared` holds the futures of what every task reads (the FMU's bytes, the setup) and the
    setup itself; `inputs` the futures of the input rows by key. All were scattered to every
    worker once, so a task carries only its case.
    """
    from dask.distributed import as_completed

    setup = shared["setup"]
    futures = {}
    for k, case in enumerate(cases):
        future = client.submit(evaluate_case, shared["fmu"], shared["setup_future"], case, inputs[case["inputs"]],
                               key=f"eval-{batch_id}-{k}-{time.monotonic_ns()}", pure=False,
                               retries=retries)
        futures[future] = k
    outcomes: list[dict | None] = [None] * len(cases)
    for future in as_completed(list(futures)):
        k = futures[future]
        try:
            outcomes[k] = future.result()
        except Exception as e:  # the task failed more than `retries` times
            outcomes[k] = {"measures": [None] * len(setup["measures"]), "status": "failed",
                           "message": f"dask: {type(e).__name__}: {e}", "wall": 0.0}
    return outcomes


def run(problem: Path, client, binary: Path, extra: list[str], out: Path | None = None) -> int:
    """Drives one `suspension-fmu optimize --evaluator stdio` run; returns its exit code."""
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    command = [str(binary), "optimize", str(problem), "--evaluator", "stdio", "--workers", str(workers)]
    if out is not None:
        command += ["--out", str(out)]
    command += extra
    process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    shared: dict = {}
    inputs: dict = {}
    for line in process.stdout:
        message = json.loads(line)
        kind = message["type"]
        if kind == "setup":
            shared = {"setup": message,
                      "setup_future": client.scatter(message, broadcast=True, hash=False),
                      "fmu": client.scatter(Path(message["fmu"]).read_bytes(), broadcast=True, hash=True)}
        elif kind == "batch":
            for key, rows in message["inputs"].items():
                inputs[key] = client.scatter(rows, broadcast=True, hash=False)
            outcomes = evaluate_batch(client, shared, message["cases"], inputs, message["id"])
            process.stdin.write(json.dumps({"type": "results", "id": message["id"], "outcomes": outcomes},
                                           allow_nan=False) + "\n")
            process.stdin.flush()
        elif kind == "done":
            break
    process.stdin.close()
    return process.wait()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m suspension_fmu.campaign", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("problem", type=Path)
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://HOST:8786")
    where.add_argument("--local", type=int, metavar="N", help="start a LocalCluster of N single-threaded workers")
    parser.add_argument("--binary", type=Path, default=default_binary(),
                        help="the suspension-fmu executable (default: target/release/suspension-fmu)")
    parser.add_argument("--out", type=Path, help="directory of the result files (default: results)")
    for flag in ("--budget", "--seed", "--method", "--samples", "--seeds", "--seed-variable"):
        parser.add_argument(flag, help=f"passed to `suspension-fmu optimize {flag}`")
    args = parser.parse_args(argv)
    if not args.binary.is_file():
        parser.error(f"{args.binary} missing: build it with `cargo build --release`")
    extra = []
    for flag in ("budget", "seed", "method", "samples", "seeds", "seed_variable"):
        value = getattr(args, flag)
        if value is not None:
            extra += ["--" + flag.replace("_", "-"), value]
    from dask.distributed import Client, LocalCluster

    if args.local:
        with LocalCluster(n_workers=args.local, threads_per_worker=1, processes=True) as cluster, \
                Client(cluster) as client:
            return run(args.problem, client, args.binary, extra, args.out)
    with Client(args.scheduler) as client:
        return run(args.problem, client, args.binary, extra, args.out)


if __name__ == "__main__":
    sys.exit(main())
