"""Fault injection: `kill -9` the driver or a worker at random points of a small run and
a small learn (several seeds), finish with a rerun, and compare with an undisturbed run:
the same summary.csv, the same checkpoints, the same store."""

from __future__ import annotations

import csv
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

pytest.importorskip("mujoco")
pytest.importorskip("placo")
pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="kill -9")

SCENARIO = {
    "name": "faults", "robot": "fullsize", "simulators": ["mujoco"],
    "controllers": ["none", {"name": "tripod", "params": {"parameters": "initial"}}],
    "timestep_s": 0.002, "settle_s": 0.2, "duration_s": 1.4, "mcap": True,
    "push": {"duration_s": 0.1, "magnitudes_N": [240, 280, 320], "angles_deg": [0]},
    "learning": {"learner": "cma", "trials": 6, "learner_params": {"popsize": 3}},
}
VOLATILE = ("wall_s",)  # what a rerun may change: how long an episode took


def command(kind: str, scenario: Path, out: Path) -> list[str]:
    cmd = [sys.executable, "-m", "fallbench.cli", kind, str(scenario), "--out", str(out),
           "--workers", "2"]
    return cmd + (["--no-install"] if kind == "learn" else [])


def finish(kind: str, scenario: Path, out: Path) -> None:
    done = subprocess.run(command(kind, scenario, out), capture_output=True, text=True,
                          timeout=600, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    assert done.returncode == 0, done.stderr[-2000:]


def workers_of(pid: int) -> list[int]:
    """The spawned worker processes of ``pid``."""
    out = subprocess.run(["ps", "-o", "pid=,args=", "--ppid", str(pid)], capture_output=True,
                         text=True).stdout
    return [int(line.split()[0]) for line in out.splitlines() if "multiprocessing" in line
            and "resource_tracker" not in line]


def progress(kind: str, out: Path) -> int:
    """Episodes written (run) or trials checkpointed (learn)."""
    if kind == "run":
        return len(list((out / "episodes").glob("*.json")))
    return sum(max(0, len(p.read_text().splitlines()) - 1)
               for p in (out / "learn_cma").glob("*.jsonl"))


def disturb(kind: str, scenario: Path, out: Path, victim: str, seed: int, total: int) -> bool:
    """Start ``kind``, wait for a random part of it to be done, then kill -9 the driver
    (and its workers) or one worker; then finish it with a rerun. True if the kill
    landed (the command was still running)."""
    rng = random.Random(seed)
    target = rng.randint(1, total - 1)
    proc = subprocess.Popen(command(kind, scenario, out), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if progress(kind, out) >= target:
            break
        time.sleep(0.01)
    time.sleep(rng.uniform(0.0, 0.3))
    landed = False
    if proc.poll() is None:
        if victim == "driver":
            os.killpg(proc.pid, signal.SIGKILL)
            landed = True
        else:
            pids = workers_of(proc.pid)
            if pids:
                os.kill(rng.choice(pids), signal.SIGKILL)
                landed = True
    proc.wait(timeout=300)
    finish(kind, scenario, out)
    return landed


def summary(out: Path) -> list[dict]:
    with (out / "summary.csv").open(newline="") as f:
        return [{k: v for k, v in r.items() if k not in VOLATILE} for r in csv.DictReader(f)]


def checkpoints(out: Path) -> dict[str, list]:
    out_dir = out / "learn_cma"
    return {p.name: [{k: t[k] for k in ("trial", "u", "params", "cost", "metrics")}
                     for t in map(json.loads, p.read_text().splitlines()[1:])]
            for p in sorted(out_dir.glob("*.jsonl"))}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    root = tmp_path_factory.mktemp("faults")
    scenario = root / "faults.yaml"
    scenario.write_text(yaml.safe_dump(SCENARIO))
    finish("run", scenario, root / "ref")
    finish("learn", scenario, root / "ref")
    return scenario, root / "ref"


@pytest.mark.parametrize("victim, seed", [("driver", 0), ("driver", 1), ("driver", 2),
                                          ("worker", 3), ("worker", 4)])
def test_a_killed_run_finishes_as_if_undisturbed(reference, tmp_path, victim, seed):
    scenario, ref = reference
    assert disturb("run", scenario, tmp_path / "out", victim, seed, total=6)
    assert summary(tmp_path / "out") == summary(ref)


@pytest.mark.parametrize("victim, seed", [("driver", 5), ("driver", 6), ("driver", 7),
                                          ("worker", 8), ("worker", 9)])
def test_a_killed_learn_finishes_as_if_undisturbed(reference, tmp_path, victim, seed):
    scenario, ref = reference
    out = tmp_path / "out"
    assert disturb("learn", scenario, out, victim, seed, total=3 * 7)
    assert checkpoints(out) == checkpoints(ref)
    name = "tripod-fullsize-mujoco.json"
    assert json.loads((out / "learn_cma" / name).read_text()) == json.loads(
        (ref / "learn_cma" / name).read_text())
