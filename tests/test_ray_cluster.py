"""A real Ray cluster: a head and a separate worker node, each its own `ray start`
process tree, one CPU each; `fallbench run` and `fallbench learn` on it (two tasks at a
time, so both nodes work) give the local executor's summary and store."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from fallbench.cli import main

pytest.importorskip("ray")
pytest.importorskip("mujoco")
pytestmark = pytest.mark.cluster

SCENARIO = {
    "name": "cluster", "robot": "fullsize", "simulators": ["mujoco"],
    "controllers": ["none", {"name": "tripod", "params": {"parameters": "initial"}}],
    "timestep_s": 0.002, "settle_s": 0.2, "duration_s": 1.5, "mcap": False,
    "push": {"body": "trunk", "duration_s": 0.1, "magnitudes_N": [260, 320],
             "angles_deg": [0]},
    "learning": {"learner": "cma", "trials": 3},
}


def _ray() -> str:
    exe = Path(sys.executable).with_name("ray")
    return str(exe) if exe.exists() else (shutil.which("ray") or "")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    ray = _ray()
    if not ray:
        pytest.skip("no `ray` command")
    port = _free_port()
    temp = tmp_path_factory.mktemp("ray")
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    run = dict(env=env, capture_output=True, text=True, timeout=180)
    head = subprocess.run([ray, "start", "--head", f"--port={port}", "--num-cpus=1",
                           "--include-dashboard=false", f"--temp-dir={temp}"], **run)
    assert head.returncode == 0, head.stderr[-2000:]
    address = f"127.0.0.1:{port}"
    try:
        node = subprocess.run([ray, "start", f"--address={address}", "--num-cpus=1"], **run)
        assert node.returncode == 0, node.stderr[-2000:]
        check = subprocess.run([sys.executable, "-c", (
            f"import ray; ray.init(address={address!r}, log_to_driver=False); "
            "print(sum(n['Alive'] for n in ray.nodes()))")], **run)
        assert check.stdout.strip().splitlines()[-1] == "2", check.stdout + check.stderr
        yield address
    finally:
        subprocess.run([ray, "stop", "--force"], **run)


def _run_and_learn(tmp_path: Path, name: str, *extra: str):
    import csv
    import json

    scenario = tmp_path / "cluster.yaml"
    scenario.write_text(yaml.safe_dump(SCENARIO))
    out = tmp_path / name
    assert main(["run", str(scenario), "--out", str(out), *extra]) == 0
    assert main(["learn", str(scenario), "--out", str(out), "--no-install", *extra]) == 0
    with (out / "summary.csv").open() as f:
        rows = [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]
    return rows, json.loads((out / "learn_cma" / "tripod-fullsize-mujoco.json").read_text())


def test_a_two_node_cluster_gives_the_local_results(cluster, tmp_path, monkeypatch):
    """On a node of the cluster, ``--address auto`` finds it (as Ray does: RAY_ADDRESS,
    then the head's address file), as a user on the head node would run it; ``auto``
    never falls back to a local instance: without a cluster it fails."""
    import ray

    local = _run_and_learn(tmp_path, "local", "--workers", "1")
    monkeypatch.setenv("RAY_ADDRESS", cluster)
    on_cluster = _run_and_learn(tmp_path, "cluster", "--executor", "ray", "--address",
                                "auto", "--workers", "2")
    if ray.is_initialized():
        ray.shutdown()
    assert on_cluster[0] == local[0] and len(local[0]) == 4
    assert on_cluster[1] == local[1]
