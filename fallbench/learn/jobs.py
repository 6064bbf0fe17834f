"""Learn a controller's parameters per push: trials, checkpoints, parallel jobs.

One *job* learns the learnable parameters (:mod:`fallbench.core.learnable`) of one push
on one engine. Trial 0 runs the controller at its initial values (and gives the push's
lookup key, the GFPE for the tripod); then the learner proposes ``trials`` more, one at
a time (ask/tell). Every trial is appended to the job's checkpoint
(``learn_<learner>/<engine>__<push>N_<angle>deg.jsonl``, flushed and fsynced) before
the next one starts, so an interrupted run, even a ``kill -9``, resumes where it
stopped: the learner is rebuilt from its seed and replayed through the recorded trials,
and no trial runs twice. The cost of a trial is :func:`fallbench.learn.cost.trial_cost`.

A checkpoint's header holds everything that can change a trial: the learning settings
and the trial episode's resolved configuration (plugin versions, robot files, engine and
controller settings, the scenario's push and times;
:func:`fallbench.run.cache.episode_config`). A checkpoint of other settings is refused
with one line naming what changed.

A trial is only what an episode computed: a task whose worker dies is run once more,
and if it dies again the run stops with an error, keeping every finished trial.

The learner works in normalised units: ``u = (x - x0) / scale`` with ``x0`` the initial
values and ``scale`` each parameter's (the controller's own, or ``learning.scales``).
Each job is seeded from the scenario seed and its engine and push, so the result does
not depend on the number of workers.
"""

from __future__ import annotations

import json
import os
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fallbench.config.learning import LearningSpec
from fallbench.config.scenario import ControllerSpec, EpisodeSpec
from fallbench.core.learnable import LearnableContract, LearnableParams
from fallbench.core.store import ParameterStore
from fallbench.errors import FallbenchError, InputError

CHECKPOINT_FORMAT = 2


class LearningFailed(FallbenchError):
    """A trial could not be run (its worker died twice, or the task itself failed)."""


def job_seed(seed: int, engine: str, push_N: float, angle_deg: float) -> int:
    return (seed * 1_000_003 + zlib.crc32(f"{engine}:{push_N:g}:{angle_deg:g}".encode())) % 2**31


@dataclass(frozen=True)
class Job:
    engine: str
    push_N: float
    angle_deg: float

    @property
    def key(self) -> str:
        return f"{self.engine}__{self.push_N:g}N_{self.angle_deg:g}deg"


@dataclass
class JobResult:
    job: Job
    trials: list[dict]  # trial 0 (initial) first
    header: dict = field(default_factory=dict)

    @property
    def best(self) -> dict:
        return min(self.trials, key=lambda t: (t["cost"], t["trial"]))


# Checkpoints ---------------------------------------------------------------------------
def _read_checkpoint(path: Path, header: dict) -> list[dict]:
    """The trials of a checkpoint written with ``header``; a cut-off last line (a crash
    mid-write) is dropped; anything else that is not a trial is an error."""
    if not path.is_file():
        return []
    data = path.read_bytes()
    lines = data.split(b"\n")
    records, good_bytes = [], 0
    for i, line in enumerate(lines[:-1]):  # a last line without "\n" was cut off mid-write
        try:
            record = json.loads(line)
        except (ValueError, RecursionError):
            raise InputError.at(str(path), f"line {i + 1}", (
                "not a checkpoint record (a garbled file?); delete it or run "
                "`fallbench learn --restart`")) from None
        if i and not _is_trial(record, i - 1):
            raise InputError.at(str(path), f"line {i + 1}", (
                "not a trial record (trial, u, params, cost); delete the file or run "
                "`fallbench learn --restart`"))
        records.append(record)
        good_bytes += len(line) + 1
    if good_bytes != len(data):
        with path.open("r+b") as f:
            f.truncate(good_bytes)
    if not records:
        return []
    old = records[0].get("header") if isinstance(records[0], dict) else None
    changed = _changed(old, header)
    if changed:
        raise InputError.at(str(path), "header", (
            f"this checkpoint was written with other settings ({', '.join(changed)}); "
            "delete it or run `fallbench learn --restart`"))
    return records[1:]


def _is_trial(record, k: int) -> bool:
    if not isinstance(record, dict) or record.get("trial") != k:
        return False
    cost = record.get("cost")
    return (isinstance(cost, (int, float)) and not isinstance(cost, bool)
            and np.isfinite(cost) and isinstance(record.get("u"), list)
            and isinstance(record.get("params"), dict)
            and all(isinstance(v, (int, float)) and np.isfinite(v) for v in record["u"]))


def _changed(old, new: dict) -> list[str]:
    """What differs between a checkpoint's header and the run's (empty: the same)."""
    if not isinstance(old, dict) or old.get("format") != new["format"]:
        return ["checkpoint format"]
    out = [k for k in ("job", "learning") if old.get(k) != new[k]]
    old_ep, new_ep = old.get("episode") or {}, new["episode"]
    out += [k for k in sorted(set(old_ep) | set(new_ep)) if old_ep.get(k) != new_ep.get(k)]
    return out


def _append(f, record: dict) -> None:
    f.write(json.dumps(record, sort_keys=True) + "\n")
    f.flush()
    os.fsync(f.fileno())


# One job: the driver side -------------------------------------------------------------
class JobState:
    """One push being learned: its checkpoint, its learner and its next trial.

    The learner lives in the driver; trials run wherever the executor puts them, and
    only the driver appends to the checkpoint. On creation, a checkpoint's trials are
    replayed through a freshly seeded learner, so it continues exactly where it stopped.
    """

    def __init__(self, scenario, spec: LearningSpec, contract: LearnableContract, job: Job,
                 checkpoint: Path, episode: dict, manager):
        self.scenario, self.spec, self.job, self.path = scenario, spec, job, checkpoint
        self.contract, self.names, self.manager = contract, contract.names, manager
        self.header = {"format": CHECKPOINT_FORMAT, "job": job.key,
                       "learning": spec.model_dump(mode="json", exclude={"trials"}),
                       "episode": episode}
        self.trials = _read_checkpoint(checkpoint, self.header)
        self.scales = np.array([spec.scales[k] for k in self.names])
        checkpoint.parent.mkdir(parents=True, exist_ok=True)
        self._file = checkpoint.open("a")
        if checkpoint.stat().st_size == 0:
            _append(self._file, {"header": self.header})
        self.learner = None
        self._asked: np.ndarray | None = None
        if self.trials:
            self._start_learner()
            for k, record in enumerate(self.trials[1: spec.trials + 1], start=1):
                u = self.learner.ask()
                if not np.allclose(u, record["u"], rtol=0, atol=1e-12):
                    raise InputError.at(str(checkpoint), f"trial {k}", (
                        "the learner does not replay this checkpoint (other code or "
                        "settings); delete it or run `fallbench learn --restart`"))
                self.learner.tell(u, record["cost"])

    def _start_learner(self) -> None:
        params = self.trials[0]["params"]
        missing = [k for k in self.names if k not in params]
        if missing:
            raise LearningFailed(f"{self.job.key}: trial 0 did not report its initial "
                                 f"{', '.join(missing)} (Controller.resolve_learnable)")
        self.x0 = np.array([params[k] for k in self.names])
        cls = self.manager.learner(self.spec.learner)
        seed = job_seed(self.scenario.seed, self.job.engine, self.job.push_N,
                        self.job.angle_deg)
        self.learner = cls(np.zeros(len(self.names)), self.spec.learner_params, seed=seed)
        self.learner.prime(self.trials[0]["cost"])

    @property
    def done(self) -> bool:
        return len(self.trials) > self.spec.trials

    @property
    def best_cost(self) -> float:
        return min(t["cost"] for t in self.trials)

    def next_task(self) -> tuple:
        """The argument of :func:`fallbench.learn.tasks.run_trial` for the next trial."""
        if not self.trials:  # trial 0: the initial parameters
            return (self.scenario, self.spec, self.job, {})
        self._asked = self.learner.ask()
        self._asked_params = self.contract.clip(
            {k: float(v) for k, v in zip(self.names, self.x0 + self._asked * self.scales)})
        return (self.scenario, self.spec, self.job, self._asked_params)

    def record(self, result: dict) -> dict:
        """Append a finished trial to the checkpoint (fsynced) and tell the learner."""
        k = len(self.trials)
        if k == 0:
            record = {"trial": 0, "u": [0.0] * len(self.names),
                      "params": result["info"].get("params", {}), **result}
        else:
            record = {"trial": k, "u": [float(v) for v in self._asked],
                      "params": self._asked_params, **result}
        _append(self._file, record)
        self.trials.append(record)
        if k == 0:
            self._start_learner()
        else:
            self.learner.tell(self._asked, record["cost"])
            self._asked = None
        return record

    def close(self) -> None:
        self._file.close()

    def result(self) -> JobResult:
        return JobResult(self.job, self.trials[: self.spec.trials + 1], self.header)


def run_jobs(scenario, spec: LearningSpec, jobs: list[Job], folder: Path, executor,
             report: Callable[[Job, int, float, float], None] | None = None,
             manager=None) -> list[JobResult]:
    """Learn every job; trials of different jobs run in parallel on ``executor``.

    Each job's trials are sequential (the learner needs each cost before its next
    proposal) and seeded per job, so the result does not depend on the executor or the
    number of workers. ``report(job, trial, cost, best)`` is called after every trial.
    """
    from fallbench.core.executor import Dispatcher
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.learn.tasks import run_trial
    from fallbench.run.cache import episode_config

    pm = manager or get_plugin_manager()
    robot = pm.robot(scenario.robot)()
    contract = pm.controller(spec.controller).learnable
    trial0 = ControllerSpec(name=spec.controller,
                            params={**spec.controller_params, "parameters": "initial"})
    states = {}
    for job in jobs:
        ep = EpisodeSpec(job.engine, trial0, job.push_N, job.angle_deg,
                         scenario.timesteps_s[0])
        states[job.key] = JobState(scenario, spec, contract, job, folder / f"{job.key}.jsonl",
                                   episode_config(scenario, ep, pm, robot), pm)
    try:
        dispatcher = Dispatcher(executor)
        for key, state in states.items():
            if report and state.trials:
                report(state.job, len(state.trials) - 1, state.trials[-1]["cost"],
                       state.best_cost)
            if not state.done:
                dispatcher.submit(run_trial, state.next_task(), key)
        failure = None
        for key, ok, value in dispatcher.results():
            state = states[key]
            if not ok:  # the first failure stops new trials; the running ones finish
                failure = failure or (f"{key}, trial {len(state.trials)}: "
                                      f"{type(value).__name__}: {value}")
                continue
            record = state.record(value)
            if report:
                report(state.job, record["trial"], record["cost"], state.best_cost)
            if not state.done and failure is None:
                dispatcher.submit(run_trial, state.next_task(), key)
        if failure is not None:
            raise LearningFailed(f"{failure} (every finished trial is kept in {folder}; "
                                 "rerun to resume)")
    finally:
        for state in states.values():
            state.close()
    return [states[job.key].result() for job in jobs]


# Stores --------------------------------------------------------------------------------
def store_from_results(robot, engine: str, spec: LearningSpec, results: list[JobResult],
                       manager=None) -> ParameterStore:
    """The store of one engine's jobs: per push, its key and its best trial's values."""
    from fallbench.core.plugins import get_plugin_manager

    pm = manager or get_plugin_manager()
    cls = pm.controller(spec.controller)
    contract = cls.learnable
    # The controller's fixed settings during learning, as it reported them (its defaults
    # included), so the store keeps meaning the same if a default changes later.
    fixed = next((r.trials[0]["info"].get("fixed_params") for r in results
                  if r.trials and r.trials[0]["info"].get("fixed_params")), None)
    if fixed is None:  # a controller that does not report them: its validated defaults
        params = cls.resolved_params(robot, spec.controller_params)
        fixed = params.model_dump(mode="json", exclude=set(LearnableParams.SOURCE_FIELDS)
                                  | set(contract.names))
    store = ParameterStore(spec.controller, robot.name, engine, key_fields=list(contract.key),
                           params=list(contract.names), offsets=contract.offsets,
                           key_unit=contract.key_unit, key_description=contract.key_description,
                           controller_params=fixed)
    for res in results:
        first, best = res.trials[0], res.best
        store.add(f"{res.job.push_N:g}N_{res.job.angle_deg:g}deg", first["info"]["key"],
                  best["params"], push_N=res.job.push_N, angle_deg=res.job.angle_deg,
                  provenance={"engine": engine, "robot": robot.name, "learner": spec.learner,
                              "trials": len(res.trials) - 1, "best_trial": best["trial"],
                              "cost_before_N": first["cost"], "cost_after_N": best["cost"],
                              "cost": spec.cost.model_dump()})
    return store
