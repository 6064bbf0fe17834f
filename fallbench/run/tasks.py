"""The functions executors run in their workers: one episode, or one learning trial.

Each worker process keeps one :class:`~fallbench.run.runner.EpisodeRunner` per scenario
(robot, kinematics and simulator instances are built once), so a task costs only its
simulation. Arguments and results are plain picklable objects.
"""

from __future__ import annotations

from typing import Any

_RUNNERS: dict[str, Any] = {}


def runner_for(scenario):
    from fallbench.run.runner import EpisodeRunner

    key = scenario.model_dump_json()
    if key not in _RUNNERS:
        _RUNNERS.clear()  # one scenario at a time per worker
        _RUNNERS[key] = EpisodeRunner(scenario)
    return _RUNNERS[key]


def run_episode(args):
    """``(scenario, episode spec)`` -> :class:`~fallbench.run.runner.EpisodeResult`."""
    scenario, spec = args
    return runner_for(scenario).run(spec)


def run_episode_files(args):
    """``(scenario, episode spec)`` -> :class:`~fallbench.run.runner.EpisodeResult` with its
    ``.npz`` and ``.mcap`` files serialised here, in the worker, and no record: the
    driver only writes bytes (compressing and encoding cost about as much as the
    episode itself, and would make the driver the bottleneck of a parallel sweep)."""
    from fallbench.run.results import episode_files

    scenario, spec = args
    runner = runner_for(scenario)
    result = runner.run(spec)
    try:
        result.files = episode_files(result, runner.robot.display_urdf_path, scenario.mcap)
    except Exception as exc:  # noqa: BLE001 - the metrics are computed: keep them
        result.files = {}
        note = f"files not written: {type(exc).__name__}: {exc}"
        result.row["error"] = "; ".join(x for x in (result.row.get("error"), note) if x)
    result.record = None
    return result
