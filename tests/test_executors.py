"""Executors: the same sweep and learning results on every executor; dead workers retried."""

from __future__ import annotations

import json

import pytest
import yaml

from fallbench.cli import main
from fallbench.core.executor import map_tasks
from fallbench.core.plugins import PluginManager
from fallbench.testing import die_once

pytest.importorskip("mujoco")

SCENARIO = {
    "name": "exec", "robot": "fullsize", "simulators": ["mujoco"],
    "controllers": ["none", {"name": "tripod", "params": {"parameters": "initial"}}],
    "timestep_s": 0.002, "settle_s": 0.2, "duration_s": 1.5, "mcap": False,
    "push": {"body": "trunk", "duration_s": 0.1, "magnitudes_N": [260, 320],
             "angles_deg": [0]},
    "learning": {"learner": "cma", "trials": 3},
}


def rows(folder):
    import csv

    with (folder / "summary.csv").open() as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def sweep_and_learn(tmp_path, name, *extra):
    scenario = tmp_path / "exec.yaml"
    scenario.write_text(yaml.safe_dump(SCENARIO))
    out = tmp_path / name
    assert main(["run", str(scenario), "--out", str(out), *extra]) == 0
    assert main(["learn", str(scenario), "--out", str(out), "--no-install", *extra]) == 0
    store = json.loads((out / "learn_cma" / "tripod-fullsize-mujoco.json").read_text())
    return rows(out), store


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    return sweep_and_learn(tmp_path_factory.mktemp("serial"), "serial", "--workers", "1")


def test_local_pool_gives_the_serial_results(serial, tmp_path):
    summary, store = sweep_and_learn(tmp_path, "pool", "--workers", "2")
    assert summary == serial[0] and len(summary) == 4
    assert store == serial[1]


def test_ray_gives_the_local_results(serial, tmp_path):
    pytest.importorskip("ray")
    summary, store = sweep_and_learn(tmp_path, "ray", "--executor", "ray", "--workers", "2")
    assert summary == serial[0]
    assert store == serial[1]


@pytest.mark.parametrize("name", ["local", "ray"])
def test_a_dead_worker_loses_only_its_task_and_is_retried_once(name, tmp_path):
    if name == "ray":
        pytest.importorskip("ray")
    executor = PluginManager().executor(name)(2)
    items = [("once", (str(tmp_path / "once"), 1, False)),
             ("always", (str(tmp_path / "always"), 2, True))]
    items += [(f"ok{i}", (str(tmp_path / f"ok{i}"), 10 + i, False)) for i in range(3)]
    for i in range(3):
        (tmp_path / f"ok{i}").write_text("")  # these never die
    with executor:
        out = {key: (ok, value) for key, ok, value in map_tasks(executor, die_once, items)}
    assert out["once"] == (True, 1)  # died, retried, returned
    assert out["always"][0] is False  # died twice: reported, not retried forever
    assert type(out["always"][1]).__name__ == "WorkerDied"
    assert all(out[f"ok{i}"] == (True, 10 + i) for i in range(3))


def test_a_dead_local_worker_gives_back_its_reserve_task_untried(tmp_path):
    """Tasks held in reserve behind a task that kills its worker run once, normally."""
    from fallbench_executors.local import LocalExecutor

    for i in range(4):
        (tmp_path / f"ok{i}").write_text("")
    with LocalExecutor(2) as executor:
        died = executor.submit(die_once, (str(tmp_path / "dies"), 0, True))
        others = {executor.submit(die_once, (str(tmp_path / f"ok{i}"), i, False)): i
                  for i in range(4)}
        executor._feed()
        held = [[task[0] for task in w.tickets] for w in executor._workers]
        assert held[0][0] == died and len(held[0]) == 2  # a reserve behind the dying task
        assert sum(map(len, held)) == 3
        out = {}
        while executor.pending():
            ticket, ok, value = executor.wait()
            out[ticket] = (ok, value)
    assert type(out[died][1]).__name__ == "WorkerDied"
    assert {out[t] for t in others} == {(True, i) for i in range(4)}
    assert len(out) == 5  # every task reported exactly once
