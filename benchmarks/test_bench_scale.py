"""Episodes per controller, one learning trial, a 21-push sweep on 1 and 2 workers, memory.

- ``episode-per-controller``: one 280 N episode (3.5 s at 1 ms) on MuJoCo per
  controller, including the metrics;
- ``learning-trial``: one tripod learning trial (:func:`fallbench.learn.tasks.run_trial`), with
  and without bulk stepping of its holding stretches;
- ``sweep-workers``: the paper's 21 pushes with ``none`` and the tripod (42 episodes)
  on the local executor with 1 and 2 workers, started and warmed up before timing (so
  the ratio is the steady-state scaling; worker start-up is reported apart);
- ``memory``: the peak resident memory of ``fallbench run`` on the whole push sweep
  (105 episodes, with recordings and MCAP files), in one process.

``make bench`` runs these with the others; the ratios are printed at the end.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fallbench.config.learning import LearningSpec
from fallbench.config.scenario import ControllerSpec, EpisodeSpec, Scenario
from fallbench.core.executor import map_tasks
from fallbench.core.plugins import PluginManager
from fallbench.learn.jobs import Job
from fallbench.learn.tasks import run_trial
from fallbench.run.tasks import run_episode, run_episode_files

pytest.importorskip("mujoco")
ROOT = Path(__file__).resolve().parents[1]
PUSHES = [(m, a) for m in (240, 260, 280, 300, 320, 340, 360) for a in (0, 20, 30)]


def scenario(controllers=("none",), **kw) -> Scenario:
    return Scenario.model_validate({**dict(
        name="bench", robot="fullsize", simulators=["mujoco"], controllers=list(controllers),
        timestep_s=0.001, settle_s=0.5, duration_s=3.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0])), **kw})


@pytest.mark.parametrize("controller", ["none", "limp", "knee", "tripod"])
def test_episode_per_controller(benchmark, controller):
    benchmark.group = "episode-per-controller"
    sc = scenario([controller])
    spec = sc.episodes()[0]
    result = benchmark.pedantic(run_episode, args=((sc, spec),), rounds=3, warmup_rounds=1)
    assert result.status == "ok"


@pytest.mark.parametrize("stepping", ["bulk", "step_by_step"])
def test_learning_trial(benchmark, stepping, monkeypatch):
    """One tripod trial; ``bulk``: its holding stretches (standing before the trigger,
    locked after the landing) go through MuJoCo's ``rollout``; ``step_by_step``: every
    step through ``mj_step`` (the same trial, bit for bit)."""
    import fallbench.run.runner as runner_mod

    benchmark.group = "learning-trial"
    if stepping == "step_by_step":
        monkeypatch.setattr(runner_mod, "BULK_STEPS", 1)
    sc = scenario(["tripod"])
    spec = LearningSpec(controller="tripod")
    job = Job("mujoco", 280.0, 0.0)
    out = benchmark.pedantic(run_trial, args=((sc, spec, job, {"step_x_m": 0.1}),),
                             rounds=5, warmup_rounds=1)
    assert out["metrics"]["status"] == "ok" and out["cost"] > 0
    benchmark.extra_info["stepping"] = stepping


ENGINES = [e for e in ("mujoco", "pybullet", "dart")
           if PluginManager().registry("simulator").get(e).available]


@pytest.mark.parametrize("engine", ENGINES)
def test_learning_trial_per_engine(benchmark, engine):
    """One tripod trial as `fallbench learn scenarios/learn_tripod.yaml` runs it (280 N,
    0 deg, the trial ended once the robot is at rest), per engine."""
    benchmark.group = "learning-trial-per-engine"
    sc = scenario(["tripod"], simulators=[engine])
    spec = LearningSpec.model_validate({"controller": "tripod", "end_at_rest": {}})
    out = benchmark.pedantic(run_trial, args=((sc, spec, Job(engine, 280.0, 0.0), {}),),
                             rounds=3, warmup_rounds=1)
    assert out["metrics"]["status"] == "ok" and out["cost"] > 0
    benchmark.extra_info["trial_engine"] = engine


def _sweep_items(sc):
    specs = [EpisodeSpec("mujoco", ControllerSpec(name=c, params=p), float(m), float(a), 0.001)
             for c, p in (("none", {}), ("tripod", {"parameters": "initial"}))
             for m, a in PUSHES]
    return [(s.episode_id, (sc, s)) for s in specs]


@pytest.mark.parametrize("workers", [1, 2])
def test_sweep_workers(benchmark, workers, tmp_path):
    """What `fallbench run` does: workers run the episodes and serialise their .npz and
    .mcap files; the driver writes each episode's files and the summary."""
    from fallbench.run.results import ResultsDir
    from fallbench.run.runner import EpisodeRunner
    from fallbench_executors.local import LocalExecutor

    benchmark.group = "sweep-workers"
    sc = scenario(["none", "tripod"], mcap=True)
    items = _sweep_items(sc)
    results = ResultsDir(tmp_path / "sweep", sc, EpisodeRunner(sc))
    with LocalExecutor(workers) as executor:
        t0 = time.perf_counter()
        list(map_tasks(executor, run_episode_files, items[:workers]))  # start, warm workers
        startup_s = time.perf_counter() - t0

        def sweep():
            for _, ok, result in map_tasks(executor, run_episode_files, items):
                assert ok and result.status == "ok"
                results.write_episode(result)
                results.write_summary()

        # a warm-up sweep first: every worker has run both controllers once (their
        # first episode builds the IK and kinematics models) before a round is timed
        benchmark.pedantic(sweep, rounds=3, warmup_rounds=1)
    assert len(list((tmp_path / "sweep").rglob("*.mcap"))) == len(items)
    benchmark.extra_info.update({"episodes": len(items), "workers": workers,
                                 "cpu_count": os.cpu_count(),
                                 "startup_s": round(startup_s, 2)})


@pytest.mark.parametrize("workers", [2])
def test_two_plain_processes(benchmark, workers):
    """The machine's own scaling: the same 42 episodes split over two independent
    processes (no executor, nothing written), against one process doing all 42."""
    benchmark.group = "sweep-plain-processes"
    code = ("import sys, time; from benchmarks.test_bench_scale import scenario, _sweep_items;"
            "from fallbench.run.tasks import run_episode; sc = scenario(['none', 'tripod']);"
            "items = _sweep_items(sc)[int(sys.argv[1])::int(sys.argv[2])];"
            "run_episode(items[0][1]); t = time.perf_counter();"
            "[run_episode(arg) for _, arg in items]; print(time.perf_counter() - t)")

    def timed(parts: int) -> float:
        procs = [subprocess.Popen([sys.executable, "-c", code, str(i), str(parts)],
                                  stdout=subprocess.PIPE, text=True, cwd=ROOT)
                 for i in range(parts)]
        return max(float(p.communicate()[0].split()[-1]) for p in procs)

    one = timed(1)
    two = benchmark.pedantic(timed, args=(workers,), rounds=1, warmup_rounds=0)
    benchmark.extra_info.update({"one_process_s": round(one, 2), "two_processes_s":
                                 round(two, 2), "speedup": round(one / two, 2)})


def test_memory_of_a_full_push_sweep(benchmark, tmp_path):
    """Peak resident memory of `fallbench run scenarios/push_sweep.yaml` (one process)."""
    benchmark.group = "memory"

    peak = {}
    # The high-water mark of the CLI's own memory map (/proc VmHWM): ru_maxrss would
    # also count the pytest image the child was forked from.
    code = ("import sys, fallbench.cli as cli; rc = cli.main(sys.argv[1:]); "
            "print(next(x for x in open('/proc/self/status') if x.startswith('VmHWM'))); "
            "sys.exit(rc)")

    def run():
        cmd = [sys.executable, "-c", code, "run", str(ROOT / "scenarios" / "push_sweep.yaml"),
               "--out", str(tmp_path / "sweep"), "--workers", "1", "--force"]
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        assert done.returncode == 0, done.stderr[-2000:]
        line = next(x for x in done.stdout.splitlines() if x.startswith("VmHWM"))
        peak["MB"] = int(line.split()[1]) / 1024.0  # kB

    benchmark.pedantic(run, rounds=1, warmup_rounds=0)
    peak_MB = peak["MB"]
    benchmark.extra_info.update({"peak_rss_MB": round(peak_MB, 1), "episodes": 105})
    assert peak_MB < 1024.0, f"peak resident memory {peak_MB:.0f} MB"


def test_ray_nodes(benchmark, tmp_path_factory):
    """Episodes per second on a real Ray cluster of separate node processes (`ray start`,
    one CPU each): the head alone, then with a worker node; the same 42 episodes."""
    import shutil
    import socket

    # Ray's socket paths live under its temp dir and may not exceed 107 bytes: a short one.
    tmp_path = tmp_path_factory.mktemp("ray")

    pytest.importorskip("ray")
    import ray

    exe = Path(sys.executable).with_name("ray")
    ray_cli = str(exe) if exe.exists() else shutil.which("ray")
    if not ray_cli:
        pytest.skip("no `ray` command")
    from fallbench_executors.ray_executor import RayExecutor

    benchmark.group = "ray-nodes"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"127.0.0.1:{port}"
    run = dict(env={**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}, capture_output=True,
               text=True, timeout=180)
    sc = scenario(["none", "tripod"])
    items = _sweep_items(sc)
    rates = {}
    try:
        head = subprocess.run([ray_cli, "start", "--head", f"--port={port}", "--num-cpus=1",
                               "--include-dashboard=false", f"--temp-dir={tmp_path}"], **run)
        assert head.returncode == 0, head.stderr[-2000:]
        for nodes in (1, 2):
            if nodes == 2:
                node = subprocess.run([ray_cli, "start", f"--address={address}",
                                       "--num-cpus=1"], **run)
                assert node.returncode == 0, node.stderr[-2000:]
            executor = RayExecutor(nodes, address=address)
            list(map_tasks(executor, run_episode, items[:nodes]))  # warm the workers
            t0 = time.perf_counter()
            for _, ok, result in map_tasks(executor, run_episode, items):
                assert ok and result.status == "ok"
            rates[nodes] = len(items) / (time.perf_counter() - t0)
            executor.close()
            if ray.is_initialized():
                ray.shutdown()
    finally:
        subprocess.run([ray_cli, "stop", "--force"], **run)
    benchmark.pedantic(lambda: None, rounds=1)
    benchmark.extra_info.update({"ray_episodes_per_s": {str(k): round(v, 2)
                                                        for k, v in rates.items()},
                                 "episodes": len(items)})
