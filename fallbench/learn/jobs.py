"""Learn a controller's parameters per push: trials, cost, checkpoints, parallel jobs.

One *job* learns the parameters of one push on one engine. Trial 0 runs the
controller at its initial parameters (and gives the GFPE of the push); then the
learner proposes ``trials`` more, one at a time (ask/tell). Every trial is appended to
the job's checkpoint (``learn/<engine>__<push>N_<angle>deg.jsonl``, flushed and
fsynced) before the next one starts, so an interrupted run, even a ``kill -9``, resumes
where it stopped: the learner is rebuilt from its seed and replayed through the
recorded trials, and no trial runs twice.

The cost of a trial (the paper's eq. (3)-(4), with the impact links of
:mod:`fallbench.metrics.episode`)::

    cost = alpha F_foot + beta F_hand + other_weight F_other + Gamma [final CoM height < Z_thresh]
           + ke_weight max KE

With ``body_contact_penalty`` (off by default), Gamma is also added when the trunk,
pelvis or head touches the ground: the other half of the tripod check, for robots whose
impact forces are small beside Gamma's job of ruling such landings out.

``F_foot`` is the largest impact force on either foot (the swing foot's landing, or the
stance foot's if it lifts and lands again), ``F_hand`` on either hand and ``F_other``
on any other link (knees, forearms, trunk, ...): landing on the forearms or the knees
is not a tripod, and costs what it hits. ``F`` is the 10 ms windowed peak by default
(``peak: raw`` uses the per-step peak, as the paper does). A diverged or failed trial
costs ``diverged_cost_N``.

The learner works in normalised units: ``u = (x - x0) / scale`` with ``x0`` the initial
parameters; ``scale`` is 5 cm for the step point and 10 deg for the shoulder angles.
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
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from fallbench.core.robot import BODY_ROLES
from fallbench.errors import InputError
from fallbench.learn.store import SIX

CHECKPOINT_FORMAT = 1
DEFAULT_SCALES = {"step_x_m": 0.05, "step_y_m": 0.05, "left_shoulder_pitch_deg": 10.0,
                  "left_shoulder_roll_deg": 10.0, "right_shoulder_pitch_deg": 10.0,
                  "right_shoulder_roll_deg": 10.0}


class CostSpec(BaseModel):
    """The trial cost (see the module docstring); forces in N."""

    model_config = ConfigDict(extra="forbid")
    alpha: float = Field(1.0, ge=0, description="weight of the foot impact force")
    beta: float = Field(1.0, ge=0, description="weight of the hand impact force")
    other_weight: float = Field(1.0, ge=0, description="weight of any other link's impact")
    peak: Literal["10ms", "raw"] = Field("10ms", description="windowed (10 ms) or raw peak")
    penalty_N: float = Field(5000.0, ge=0, description="Gamma: added if the CoM drops too low")
    com_threshold_m: float = Field(0.35, description="Z_thresh on the final CoM height")
    body_contact_penalty: bool = Field(
        False, description="add Gamma also when the trunk, pelvis or head touches the ground")
    ke_weight_N_per_J: float = Field(
        0.0, ge=0, description="weight of the peak kinetic energy (0: the paper's cost)")
    diverged_cost_N: float = Field(1.0e5, gt=0, description="cost of a diverged trial")


class LearningSpec(BaseModel):
    """The ``learning:`` section of a scenario."""

    model_config = ConfigDict(extra="forbid")
    controller: str = Field("tripod", description="the controller whose parameters are learned")
    controller_params: dict[str, Any] = Field(default_factory=dict,
                                              description="its fixed (not learned) parameters")
    learner: str = Field("pg", description="a registered learner (pg, cma)")
    learner_params: dict[str, Any] = Field(default_factory=dict)
    trials: int = Field(60, ge=1, description="learner trials per push (after trial 0)")
    cost: CostSpec = Field(default_factory=CostSpec)
    scales: dict[str, float] = Field(default_factory=lambda: dict(DEFAULT_SCALES),
                                     description="normalisation of each parameter")


def trial_cost(row: dict, per_link: list, robot, cost: CostSpec) -> tuple[float, dict]:
    """The cost of one episode and its parts."""
    if row.get("status") != "ok":
        return cost.diverged_cost_N, {"status": row.get("status")}
    attr = "peak_10ms_N" if cost.peak == "10ms" else "peak_N"
    feet = {robot.link("left_foot"), robot.link("right_foot")}
    hands = {robot.link("left_hand"), robot.link("right_hand")}
    parts = {"foot_N": 0.0, "hand_N": 0.0, "other_N": 0.0}
    other_links = []
    body = {robot.link(role) for role in BODY_ROLES}
    for imp in per_link:
        key = "foot_N" if imp.link in feet else "hand_N" if imp.link in hands else "other_N"
        parts[key] = max(parts[key], float(getattr(imp, attr)))
        if key == "other_N":
            other_links.append(imp.link)
    low = float(row["final_com_height_m"]) < cost.com_threshold_m
    touched = cost.body_contact_penalty and bool(body & set(other_links))
    parts["penalty_N"] = cost.penalty_N if low or touched else 0.0
    parts["other_links"] = ";".join(other_links)
    parts["ke_N"] = cost.ke_weight_N_per_J * float(row.get("max_kinetic_energy_J") or 0.0)
    total = (cost.alpha * parts["foot_N"] + cost.beta * parts["hand_N"]
             + cost.other_weight * parts["other_N"] + parts["penalty_N"] + parts["ke_N"])
    return float(total), parts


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
    if not path.is_file():
        return []
    lines = path.read_text().split("\n")
    records, good_bytes = [], 0
    for line in lines[:-1]:  # a last line without "\n" was cut off mid-write
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            break
        good_bytes += len(line.encode()) + 1
    if good_bytes != path.stat().st_size:
        with path.open("r+b") as f:
            f.truncate(good_bytes)
    if not records:
        return []
    if not _same_header(records[0].get("header"), header):
        raise InputError.at(str(path), "header", (
            "this checkpoint was written for other learning settings; delete it or run "
            "`fallbench learn --restart`"))
    return records[1:]


def _same_header(old, new: dict) -> bool:
    """The checkpoint's settings are the run's. The learning settings are compared as
    validated specs, so a checkpoint written before a setting existed still matches
    when the run leaves that setting at its default."""
    if not isinstance(old, dict):
        return False
    old, new = dict(old), dict(new)
    old_learning, new_learning = old.pop("learning", None), new.pop("learning", None)
    if old != new or not isinstance(old_learning, dict):
        return False
    try:
        spec = LearningSpec.model_validate(old_learning)
    except ValueError:
        return False
    return spec.model_dump(mode="json", exclude={"trials"}) == new_learning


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

    def __init__(self, scenario, spec: LearningSpec, job: Job, checkpoint: Path):
        self.scenario, self.spec, self.job, self.path = scenario, spec, job, checkpoint
        self.header = {"format": CHECKPOINT_FORMAT, "job": job.key,
                       "learning": spec.model_dump(mode="json", exclude={"trials"}),
                       "seed": scenario.seed, "timestep_s": scenario.timesteps_s[0],
                       "duration_s": scenario.duration_s}
        self.trials = _read_checkpoint(checkpoint, self.header)
        self.scales = np.array([spec.scales[k] for k in SIX])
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
        from fallbench.core.plugins import get_plugin_manager

        self.x0 = np.array([self.trials[0]["params"][k] for k in SIX])
        cls = get_plugin_manager().learner(self.spec.learner)
        seed = job_seed(self.scenario.seed, self.job.engine, self.job.push_N,
                        self.job.angle_deg)
        self.learner = cls(np.zeros(len(SIX)), self.spec.learner_params, seed=seed)
        self.learner.prime(self.trials[0]["cost"])

    @property
    def done(self) -> bool:
        return len(self.trials) > self.spec.trials

    @property
    def best_cost(self) -> float:
        return min(t["cost"] for t in self.trials)

    def next_task(self) -> tuple:
        """The argument of :func:`fallbench.run.tasks.run_trial` for the next trial."""
        if not self.trials:  # trial 0: the initial parameters
            return (self.scenario, self.spec, self.job, {})
        self._asked = self.learner.ask()
        self._asked_params = {k: float(v) for k, v in
                              zip(SIX, self.x0 + self._asked * self.scales)}
        return (self.scenario, self.spec, self.job, self._asked_params)

    def record(self, result: dict) -> dict:
        """Append a finished trial to the checkpoint (fsynced) and tell the learner."""
        k = len(self.trials)
        if k == 0:
            record = {"trial": 0, "u": [0.0] * len(SIX),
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

    def failed(self, error: str) -> dict:
        """A trial whose task failed twice: it costs what a diverged episode costs."""
        return self.record({"cost": self.spec.cost.diverged_cost_N, "parts": {},
                            "info": {}, "metrics": {"status": "error", "error": error}})

    def close(self) -> None:
        self._file.close()

    def result(self) -> JobResult:
        return JobResult(self.job, self.trials[: self.spec.trials + 1], self.header)


def run_jobs(scenario, spec: LearningSpec, jobs: list[Job], folder: Path, executor,
             report: Callable[[Job, int, float, float], None] | None = None
             ) -> list[JobResult]:
    """Learn every job; trials of different jobs run in parallel on ``executor``.

    Each job's trials are sequential (the learner needs each cost before its next
    proposal) and seeded per job, so the result does not depend on the executor or the
    number of workers. ``report(job, trial, cost, best)`` is called after every trial.
    """
    from fallbench.core.executor import Dispatcher
    from fallbench.run.tasks import run_trial

    states = {job.key: JobState(scenario, spec, job, folder / f"{job.key}.jsonl")
              for job in jobs}
    try:
        dispatcher = Dispatcher(executor)
        for key, state in states.items():
            if report and state.trials:
                report(state.job, len(state.trials) - 1, state.trials[-1]["cost"],
                       state.best_cost)
            if not state.done:
                dispatcher.submit(run_trial, state.next_task(), key)
        for key, ok, value in dispatcher.results():
            state = states[key]
            record = state.record(value) if ok else state.failed(
                f"{type(value).__name__}: {value}")
            if report:
                report(state.job, record["trial"], record["cost"], state.best_cost)
            if not state.done:
                dispatcher.submit(run_trial, state.next_task(), key)
    finally:
        for state in states.values():
            state.close()
    return [states[job.key].result() for job in jobs]


# Stores --------------------------------------------------------------------------------
def store_from_results(robot: str, engine: str, spec: LearningSpec, results: list[JobResult]):
    from fallbench.learn.store import ParameterStore

    # The controller's fixed settings during learning, as it reported them (its defaults
    # included), so the store keeps meaning the same if a default changes later.
    fixed = next((r.trials[0]["info"].get("fixed_params") for r in results
                  if r.trials and r.trials[0]["info"].get("fixed_params")), None)
    if fixed is None:  # a controller that does not report them: its validated defaults
        from fallbench.core.plugins import get_plugin_manager

        pm = get_plugin_manager()
        defaults = pm.robot(robot)().controller_defaults(spec.controller)
        params = pm.controller(spec.controller).Params.model_validate(
            {**defaults, **spec.controller_params})
        fixed = params.model_dump(mode="json", exclude={"parameters", "store",
                                                        "store_engine", *SIX})
    store = ParameterStore(robot, engine, controller_params=fixed)
    for res in results:
        first, best = res.trials[0], res.best
        info = first["info"]
        store.add((info["gfpe_x_m"], info["gfpe_y_m"]), best["params"],
                  push_N=res.job.push_N, angle_deg=res.job.angle_deg,
                  provenance={"engine": engine, "robot": robot, "learner": spec.learner,
                              "trials": len(res.trials) - 1, "best_trial": best["trial"],
                              "cost_before_N": first["cost"], "cost_after_N": best["cost"],
                              "cost": spec.cost.model_dump()})
    return store
