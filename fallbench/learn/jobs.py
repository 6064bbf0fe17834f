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

import dataclasses
import json
import os
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fallbench.config.learning import LearningSpec
from fallbench.config.scenario import ControllerSpec, EpisodeSpec, push_key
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
        return f"{self.engine}__{push_key(self.push_N, self.angle_deg)}"


@dataclass
class JobResult:
    job: Job
    trials: list[dict]  # trial 0 (initial) first
    header: dict = field(default_factory=dict)
    #: the job(s) whose best values trials 1, 2, ... started from (comma-separated)
    warm_from: str | None = None
    stopped: bool = False  # stopped by the stopping rule before the budget
    #: why the push was not learned: its trial 0 did not use the learned parameters (a
    #: landing other than the learned one); None for a learned push
    unused: str | None = None
    #: ``learning.robust_check``: each candidate it tried (its trial, its cost, its
    #: costs on the neighbouring pushes), cheapest first; None without the check
    robust: list[dict] | None = None
    #: trials in the checkpoint past this run's budget (a smaller ``trials`` than the
    #: run that wrote them): kept on disk, not used
    unread_trials: int = 0

    @property
    def cheapest(self) -> dict:
        return min(self.trials, key=lambda t: (t["cost"], t["trial"]))

    @property
    def best(self) -> dict:
        """The trial whose values are stored: the cheapest, or with the robust check the
        candidate that paid Gamma on the fewest neighbours (then the cheapest)."""
        if not self.robust:
            return self.cheapest
        pick = min(self.robust, key=lambda c: (
            sum(v["gamma"] for v in c["neighbours"].values()), c["cost_N"], c["trial"]))
        return next(t for t in self.trials if t["trial"] == pick["trial"])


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
    out += [k for k in sorted(set(old_ep) | set(new_ep))
            if not _same(old_ep.get(k), new_ep.get(k))]
    return out


def _same(old, new) -> bool:
    """Header values equal, a setting the old one lacks counting as equal where the new
    one leaves it unset (None: a field added to fallbench since, at its default)."""
    if isinstance(old, dict) and isinstance(new, dict):
        return all(_same(old[k], new.get(k)) if k in old else new[k] is None
                   for k in set(old) | set(new))
    return old == new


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

    A warm-started job (``warm_from``: one source job, such as the same push on the
    scenario's first simulator, or a list of them) runs trial 0 at the initial values
    (its key and its initial cost), waits for its sources to finish, runs trials 1, 2, ...
    at their best values (offsets moved with this engine's key), and then learns around
    the cheapest of those with the scales times ``warm_scale``.
    """

    def __init__(self, scenario, spec: LearningSpec, contract: LearnableContract, job: Job,
                 checkpoint: Path, episode: dict, manager,
                 warm_from: JobState | list[JobState] | None = None):
        self.scenario, self.spec, self.job, self.path = scenario, spec, job, checkpoint
        self.contract, self.names, self.manager = contract, contract.names, manager
        self.sources: list[JobState] = ([] if warm_from is None else list(warm_from)
                                        if isinstance(warm_from, list) else [warm_from])
        self._cold_if_source_unused()
        # (not the budgets, nor what only runs after the trials: mirror, the checks)
        learning = spec.model_dump(mode="json", exclude={
            "trials", "cold", "stop", "mirror", "neighbour_check", "mirror_check",
            "engine_check", "robust_check", "holdout"})
        learning["learner_params"] = self.learner_params
        self.header = {"format": CHECKPOINT_FORMAT, "job": job.key, "learning": learning,
                       "episode": episode}
        self.trials = _read_checkpoint(checkpoint, self.header)
        self._scales = np.array([spec.scales[k] for k in self.names])
        checkpoint.parent.mkdir(parents=True, exist_ok=True)
        self._file = checkpoint.open("a")
        if checkpoint.stat().st_size == 0:
            _append(self._file, {"header": self.header})
        self.learner = None
        self._asked: np.ndarray | None = None
        for i, source in enumerate(self.sources[: max(0, len(self.trials) - 1)]):
            expected = self.warm_point(i)
            got = self.trials[1 + i]["params"]
            if any(abs(got.get(k, np.nan) - v) > 1e-12 for k, v in expected.items()):
                raise InputError.at(str(checkpoint), f"trial {1 + i}", (
                    f"its warm start is not the best of {source.job.key} any more (that "
                    "push was relearned); delete it or run `fallbench learn --restart`"))
        if len(self.trials) >= self.first_learned and self.unused is None:
            self._start_learner()
            for k, record in enumerate(self.trials[self.first_learned: self.budget + 1],
                                       start=self.first_learned):
                u = self.learner.ask()
                if not np.allclose(u, record["u"], rtol=0, atol=1e-12):
                    raise InputError.at(str(checkpoint), f"trial {k}", (
                        "the learner does not replay this checkpoint (other code or "
                        "settings); delete it or run `fallbench learn --restart`"))
                self.learner.tell(u, record["cost"])

    @property
    def warm_from(self) -> JobState | None:
        """The first source of a warm start (None: a cold start)."""
        return self.sources[0] if self.sources else None

    @property
    def cold(self) -> bool:
        """No warm start reaches this push (the chain's middle magnitudes, or every push
        without a warm start)."""
        return not self.sources

    @property
    def learner_params(self) -> dict:
        """The learner's settings for this push (``learning.cold``'s on top for a cold one)."""
        if self.spec.cold is not None and self.cold:
            return {**self.spec.learner_params, **self.spec.cold.learner_params}
        return dict(self.spec.learner_params)

    @property
    def budget(self) -> int:
        """This push's trials after trial 0: ``learning.cold.trials`` for a push that starts
        cold, where set, else ``learning.trials``."""
        cold = self.spec.cold
        return cold.trials if cold is not None and self.cold else self.spec.trials

    @property
    def first_learned(self) -> int:
        """The first trial the learner proposes (trial 0 and a warm start's trials, not)."""
        return 1 + len(self.sources)

    @property
    def scales(self) -> np.ndarray:
        """Each parameter's learner unit: its scale, times ``warm_scale`` for a warm start."""
        return self._scales * (self.spec.warm_scale if self.sources else 1.0)

    def _cold_if_source_unused(self) -> bool:
        """A warm start does not start from a push that did not use the parameters (cold,
        if no source is left); True if it just dropped one."""
        used = [source for source in self.sources if source.unused is None]
        if len(used) == len(self.sources):
            return False
        self.sources = used
        return True

    def _start_learner(self) -> None:
        """The learner, centred on trial 0 (or the cheapest of a warm start's trials) and
        primed with its cost."""
        warm = self.trials[1: self.first_learned]
        centre = min(warm, key=lambda t: (t["cost"], t["trial"])) if warm else self.trials[0]
        params = centre["params"]
        missing = [k for k in self.names if k not in params]
        if missing:
            raise LearningFailed(f"{self.job.key}: trial 0 did not report its initial "
                                 f"{', '.join(missing)} (Controller.resolve_learnable)")
        self.x0 = np.array([params[k] for k in self.names])
        cls = self.manager.learner(self.spec.learner)
        seed = job_seed(self.scenario.seed, self.job.engine, self.job.push_N,
                        self.job.angle_deg)
        self.learner = cls(np.zeros(len(self.names)), self.learner_params, seed=seed)
        self.learner.prime(centre["cost"])

    def warm_point(self, i: int = 0) -> dict[str, float]:
        """The values trial ``1 + i`` of a warm-started job runs: source ``i``'s best,
        each offset parameter (the step point, from the GFPE) moved with this job's key."""
        source = self.sources[i]
        return moved_values(self.contract, source.result().best["params"],
                            source.trials[0]["info"]["key"], self.trials[0]["info"]["key"])

    @property
    def stopped(self) -> bool:
        """The stopping rule (``learning.stop``) ended this push before its budget."""
        rule, costs = self.spec.stop, [t["cost"] for t in self.trials]
        n = len(costs) - 1  # trials after trial 0
        if rule is None or n < max(rule.min_trials, rule.patience_trials) or n >= self.budget:
            return False
        before, now = min(costs[:-rule.patience_trials]), min(costs)
        return before - now < rule.min_improvement * abs(before)

    @property
    def unused(self) -> str | None:
        """Why this push is not learned: its trial 0 looked up other parameters than the
        learned ones (a directional push that lands otherwise than the learned landing),
        or it diverged before the controller looked up any (the push itself blows the
        engine up), so no trial could change it. None otherwise (or before trial 0)."""
        if not self.trials:
            return None
        params = self.trials[0]["params"]
        metrics = self.trials[0].get("metrics", {})
        if not params and metrics.get("status") == "diverged":
            return (f"diverged before the controller acted ({metrics.get('error')}): "
                    "nothing to learn; lower the push (push.magnitudes_N) or the time step")
        if not params or all(k in params for k in self.names):
            return None  # (a controller that reports nothing fails in _start_learner)
        landing = self.trials[0].get("info", {}).get("landing")
        return (f"does not use {', '.join(self.names)}"
                + (f" (it landed {landing})" if landing else "")
                + f": its trial 0 looked up {', '.join(sorted(params))}")

    @property
    def done(self) -> bool:
        return len(self.trials) > self.budget or self.stopped or self.unused is not None

    @property
    def ready(self) -> bool:
        """Whether the next trial can start (a warm start waits for its sources)."""
        return not self.done and not (len(self.trials) == 1
                                      and not all(source.done for source in self.sources))

    @property
    def best_cost(self) -> float:
        return min(t["cost"] for t in self.trials)

    def next_task(self) -> tuple:
        """The argument of :func:`fallbench.learn.tasks.run_trial` for the next trial."""
        if not self.trials:  # trial 0: the initial parameters
            return (self.scenario, self.spec, self.job, {})
        if self._cold_if_source_unused() and len(self.trials) == self.first_learned:
            self._start_learner()  # known only now: no (more) warm trials after all
        if len(self.trials) < self.first_learned:  # a warm start's trials
            self._asked = np.zeros(len(self.names))
            self._asked_params = self.warm_point(len(self.trials) - 1)
        else:
            self._asked = self.learner.ask()
            self._asked_params = self.contract.clip(
                {k: float(v) for k, v in zip(self.names, self.x0 + self._asked * self.scales)})
        return (self.scenario, self.spec, self.job, {**self.trial0_fixed, **self._asked_params})

    @property
    def trial0_fixed(self) -> dict:
        """The fixed settings that trial 0 took from the store it read (``start: store``;
        a store's ``controller_params``, such as the tripod's read by the directional
        controller): every later trial runs with them too, so that all trials run the
        motion the learned store says it was learned with."""
        return dict(self.trials[0]["info"].get("store_controller_params") or {})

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
        if k == self.first_learned - 1:
            if self.unused is None:
                self._start_learner()
        elif k >= self.first_learned:
            self.learner.tell(self._asked, record["cost"])
        self._asked = None
        return record

    def close(self) -> None:
        self._file.close()

    def result(self) -> JobResult:
        return JobResult(self.job, self.trials[: self.budget + 1], self.header,
                         ", ".join(source.job.key for source in self.sources) or None,
                         self.stopped, self.unused,
                         unread_trials=max(0, len(self.trials) - (self.budget + 1)))


def moved_values(contract: LearnableContract, params: dict, key_there, key_here
                 ) -> dict[str, float]:
    """Values learned for the push at ``key_there``, for the push at ``key_here``
    (:meth:`LearnableContract.moved`)."""
    return contract.moved({k: params[k] for k in contract.names}, key_there, key_here)


#: ``learning.warm_start`` modes: those that chain the middle magnitudes along the angle
#: from one cold push per engine, and those whose pushes also run the other engines'
#: values for the push they start from, before the search
GRID_MODES = frozenset({"grid", "grid_engines", "chain_grid"})
ENGINE_MODES = frozenset({"chain_engines", "grid_engines", "chain_grid"})


def warm_sources(jobs: list[Job], mode: str, first_engine: str) -> dict[str, Job]:
    """job key -> the job whose best values it starts from (``learning.warm_start``):
    ``first_simulator``: the same push on the first engine; ``neighbours``: per engine
    and angle, the middle magnitude (the lower of two); ``chain``: the next magnitude
    toward that middle one (which starts cold), so each push starts from the push just
    inside it (``chain_engines`` too; :func:`further_sources` adds the other
    engines' job for that push); ``grid``, ``grid_engines`` and ``chain_grid``: the
    chain, but of the middle magnitudes only the middle angle's starts cold, the others
    chaining outward from it along the angle. Sources learn first."""
    out: dict[str, Job] = {}
    if mode == "first_simulator":
        firsts = {(j.push_N, j.angle_deg): j for j in jobs if j.engine == first_engine}
        for job in jobs:
            source = firsts.get((job.push_N, job.angle_deg))
            if job.engine != first_engine and source is not None:
                out[job.key] = source
    elif mode in {"neighbours", "chain"} | GRID_MODES | ENGINE_MODES:
        groups: dict[tuple, list[Job]] = {}
        for job in jobs:
            groups.setdefault((job.engine, job.angle_deg), []).append(job)
        roots: dict[str, list[Job]] = {}
        for group in groups.values():
            group.sort(key=lambda j: j.push_N)
            middle = group[(len(group) - 1) // 2]
            roots.setdefault(middle.engine, []).append(middle)
            out.update(_chain(group) if mode != "neighbours" else
                       {j.key: middle for j in group if j is not middle})
        if mode in GRID_MODES:  # the middle magnitudes: a chain along the angle
            for line in roots.values():
                out.update(_chain(sorted(line, key=lambda j: j.angle_deg)))
    return out


def _chain(line: list[Job]) -> dict[str, Job]:
    """Along a sorted line of pushes: each push but the middle one (the lower of two) ->
    the push next to it toward the middle."""
    middle = (len(line) - 1) // 2
    return {job.key: line[i + 1 if i < middle else i - 1]
            for i, job in enumerate(line) if i != middle}


def further_sources(jobs: list[Job], sources: dict[str, Job], mode: str
                    ) -> dict[str, list[Job]]:
    """The warm starts a push runs after its source's values, before the search starts:
    ``chain_engines``: job key -> its source's push on the run's other engines;
    ``chain_grid``: those, and for a magnitude chained from the one inside it, that
    magnitude's next angle either side on its own engine (learned before it)."""
    if mode not in ENGINE_MODES:
        return {}
    by_push = {(j.engine, j.push_N, j.angle_deg): j for j in jobs}
    engines = dict.fromkeys(j.engine for j in jobs)
    out = {}
    for job in (j for j in jobs if j.key in sources):
        source = sources[job.key]
        out[job.key] = [by_push[(e, source.push_N, source.angle_deg)] for e in engines
                        if e != source.engine and (e, source.push_N, source.angle_deg) in by_push]
        if mode == "chain_grid" and source.push_N != job.push_N:
            out[job.key] += neighbours(source, jobs, ("angle",))
    return out


def sources_first(jobs: list[Job], sources: dict[str, Job],
                  extra: dict[str, list[Job]] | None = None) -> list[Job]:
    """``jobs`` ordered so that every warm start's sources (``sources`` and ``extra``)
    come before it."""
    extra = extra or {}
    depths: dict[str, int] = {}

    def depth(job: Job) -> int:
        if job.key not in depths:
            before = [s for s in [sources.get(job.key), *extra.get(job.key, [])] if s]
            depths[job.key] = 1 + max(map(depth, before)) if before else 0
        return depths[job.key]
    return sorted(jobs, key=depth)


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
    from fallbench.learn.tasks import run_trial, trial0_parameters
    from fallbench.run.cache import episode_config

    pm = manager or get_plugin_manager()
    robot = pm.robot(scenario.robot)()
    cls = pm.controller(spec.controller)
    contract = cls.learning_contract(robot, cls.resolved_params(robot, spec.controller_params))
    trial0 = ControllerSpec(name=spec.controller,
                            params={**spec.controller_params,
                                    "parameters": trial0_parameters(spec)})
    sources = warm_sources(jobs, spec.warm_start, scenario.simulators[0])
    extra = further_sources(jobs, sources, spec.warm_start)
    states = {}
    for job in sources_first(jobs, sources, extra):  # a warm start needs its sources
        ep = EpisodeSpec(job.engine, trial0, job.push_N, job.angle_deg,
                         scenario.timesteps_s[0])
        source = sources.get(job.key)
        warm = [states[j.key] for j in [source, *extra.get(job.key, [])] if j is not None]
        states[job.key] = JobState(scenario, spec, contract, job, folder / f"{job.key}.jsonl",
                                   episode_config(scenario, ep, pm, robot), pm, warm or None)
    try:
        dispatcher = Dispatcher(executor)
        waiting: list[str] = []  # warm starts whose source is still learning

        def submit(key: str) -> None:
            if states[key].ready:
                dispatcher.submit(run_trial, states[key].next_task(), key)
            elif not states[key].done:
                waiting.append(key)

        for key, state in states.items():
            if report and state.trials:
                report(state.job, len(state.trials) - 1, state.trials[-1]["cost"],
                       state.best_cost)
            submit(key)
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
            if failure is not None:
                continue
            if not state.done:
                submit(key)
            else:  # the warm starts it held back can go on
                for other in [k for k in waiting if states[k].ready]:
                    waiting.remove(other)
                    submit(other)
        if failure is not None:
            raise LearningFailed(f"{failure} (every finished trial is kept in {folder}; "
                                 "rerun to resume)")
    finally:
        for state in states.values():
            state.close()
    results = [states[job.key].result() for job in jobs]
    if spec.neighbour_check or spec.mirror_check or spec.engine_check:
        results = run_checks(scenario, spec, results, executor, states, report)
    if spec.robust_check is not None:
        results = run_robust_check(scenario, spec, results, executor, states)
    return results


def neighbours(job: Job, jobs: list[Job], along: tuple[str, ...] = ("magnitude", "angle")
               ) -> list[Job]:
    """The pushes next to ``job`` on its engine: the next magnitude either side at its
    angle, the next angle either side at its magnitude, and (``diagonal``) the pushes at
    the next magnitude and the next angle either side of both, where trained (``along``
    names which)."""
    mine = [j for j in jobs if j.engine == job.engine]
    by_push = {(j.push_N, j.angle_deg): j for j in mine}
    m, a = job.push_N, job.angle_deg
    pushes = {
        "magnitude": [(x, a) for x in _either_side([j.push_N for j in mine
                                                    if j.angle_deg == a], m)],
        "angle": [(m, x) for x in _either_side([j.angle_deg for j in mine
                                                if j.push_N == m], a)],
        "diagonal": [(x, y) for x in _either_side([j.push_N for j in mine], m)
                     for y in _either_side([j.angle_deg for j in mine], a)],
    }
    return [by_push[p] for name in along for p in pushes[name] if p in by_push]


def between_pushes(job: Job, jobs: list[Job], n: int, seed: int) -> list[Job]:
    """``n`` untrained pushes on ``job``'s engine drawn uniformly (seeded by ``seed``
    and the push) from the box between ``job`` and halfway to its next trained
    magnitude and angle either side (the push itself bounds the box at the grid's
    edge); rounded to 0.1 N and 0.1 deg, none of them ``job`` itself or a trained push."""
    mine = [j for j in jobs if j.engine == job.engine]
    trained = {(j.push_N, j.angle_deg) for j in mine}

    def half_box(values: list[float], value: float) -> tuple[float, float]:
        side = {v < value: v for v in _either_side(values, value)}
        return ((value + side[True]) / 2 if True in side else value,
                (value + side[False]) / 2 if False in side else value)
    (m0, m1) = half_box([j.push_N for j in mine if j.angle_deg == job.angle_deg], job.push_N)
    (a0, a1) = half_box([j.angle_deg for j in mine if j.push_N == job.push_N], job.angle_deg)
    rng = np.random.default_rng(job_seed(seed, job.engine, job.push_N, job.angle_deg) + 1)
    out: list[Job] = []
    for _ in range(100 * n if m1 > m0 or a1 > a0 else 0):  # (a box too small: fewer)
        push = (round(float(rng.uniform(m0, m1)), 1), round(float(rng.uniform(a0, a1)), 1))
        if push not in trained and all((j.push_N, j.angle_deg) != push for j in out):
            out.append(Job(job.engine, *push))
        if len(out) == n:
            break
    return out


def _either_side(values: list[float], value: float) -> list[float]:
    """The values next to ``value`` (one of ``values``) either side, the lower first."""
    values = sorted(set(values))
    i = values.index(value)
    return [values[k] for k in (i - 1, i + 1) if 0 <= k < len(values)]


def mirror_image(job: Job, jobs: list[Job]) -> list[Job]:
    """The push's mirror image among ``jobs`` (angle -> -angle, the same engine and
    magnitude), none for a push that is its own (0 and 180 deg) or has none."""
    key = _mirror_key(job.push_N, -job.angle_deg)
    if key == _mirror_key(job.push_N, job.angle_deg):
        return []
    return [j for j in jobs if j.engine == job.engine
            and _mirror_key(j.push_N, j.angle_deg) == key][:1]


def same_push(job: Job, jobs: list[Job]) -> list[Job]:
    """The same push on the other engines among ``jobs``, in their order."""
    return [j for j in jobs if j.engine != job.engine
            and _mirror_key(j.push_N, j.angle_deg) == _mirror_key(job.push_N, job.angle_deg)]


def candidates(job: Job, jobs: list[Job], spec: LearningSpec) -> list[Job]:
    """The pushes whose best values ``job`` tries after its trials: its neighbours
    (``neighbour_check``), its mirror image (``mirror_check``), then the same push on
    the other engines (``engine_check``)."""
    out = neighbours(job, jobs) if spec.neighbour_check else []
    if spec.mirror_check:
        out += [j for j in mirror_image(job, jobs) if j not in out]
    if spec.engine_check:
        out += same_push(job, jobs)
    return out


def _trial_on(scenario, spec: LearningSpec, states: dict, by_job: dict, params: dict,
              source: Job, target: Job) -> tuple[dict, tuple]:
    """``params``, learned for ``source``'s push, on ``target``'s (offsets moved with its
    key, as a warm start's), and the :func:`~fallbench.learn.tasks.run_trial` argument
    that runs them there."""
    state = states[target.key]
    values = moved_values(state.contract, params, by_job[source].trials[0]["info"]["key"],
                          by_job[target].trials[0]["info"]["key"])
    return values, (scenario, spec, target, {**state.trial0_fixed, **values})


def _untrained_trial(scenario, spec: LearningSpec, state: JobState, key, params: dict,
                     push: Job) -> tuple:
    """The :func:`~fallbench.learn.tasks.run_trial` argument that runs ``params``,
    learned for ``state``'s push at ``key``, on an untrained ``push``, whose own key is
    found in the episode (``learned_at_key``: the controller moves the offsets to it)."""
    values = {name: params[name] for name in state.names}
    return (scenario, spec, push, {**state.trial0_fixed, **values,
                                   "learned_at_key": key})


def run_checks(scenario, spec: LearningSpec, results: list[JobResult], executor,
               states: dict, report=None) -> list[JobResult]:
    """``learning.neighbour_check``, ``mirror_check`` and ``engine_check``: each learned
    push tries its neighbours', its mirror image's and the other engines' best values
    for it (offsets moved with its key, as a warm start's; one trial each, not
    checkpointed: rerun on a resume, the same numbers); a trial that costs less than the
    push's own best becomes its best. The trials are appended to the push's, marked with
    ``neighbour`` (the job whose values they ran)."""
    from fallbench.core.executor import map_tasks
    from fallbench.learn.tasks import run_trial

    by_job = {r.job: r for r in results}
    learned = [r for r in results if r.unused is None]
    learned_jobs = [r.job for r in learned]
    items, tried = [], {}
    for res in learned:
        for other in candidates(res.job, learned_jobs, spec):
            values, task = _trial_on(scenario, spec, states, by_job,
                                     by_job[other].best["params"], other, res.job)
            tried[(res.job, other)] = values
            items.append(((res.job, other), task))
    extra: dict[Job, list[tuple[Job, dict]]] = {}
    for (job, other), ok, value in map_tasks(executor, run_trial, items):
        if not ok:
            raise LearningFailed(f"{job.key}: the check with {other.key}'s values: "
                                 f"{type(value).__name__}: {value}")
        extra.setdefault(job, []).append((other, value))
    out = []
    for res in results:
        trials = list(res.trials)
        for other, value in sorted(extra.get(res.job, []), key=lambda x: x[0].key):
            trials.append({"trial": len(trials), "u": None, "neighbour": other.key,
                           "params": tried[(res.job, other)], **value})
            if report:
                report(res.job, len(trials) - 1, value["cost"],
                       min(t["cost"] for t in trials))
        out.append(dataclasses.replace(res, trials=trials))
    return out


def distinct_cheapest(res: JobResult, names: list[str], n: int) -> list[dict]:
    """The ``n`` cheapest trials of ``res`` whose values differ (cheapest first)."""
    out: list[dict] = []
    for trial in sorted(res.trials, key=lambda t: (t["cost"], t["trial"])):
        values = [trial["params"].get(k, np.nan) for k in names]
        if all(not np.allclose(values, [o["params"].get(k, np.nan) for k in names],
                               rtol=0, atol=1e-9) for o in out):
            out.append(trial)
        if len(out) == n:
            break
    return out


def run_robust_check(scenario, spec: LearningSpec, results: list[JobResult], executor,
                     states: dict) -> list[JobResult]:
    """``learning.robust_check``: each learned push's cheapest values run on its
    neighbouring trained pushes (:func:`neighbours`; offsets moved with their keys; one
    episode each, as a trial, not checkpointed) and on ``between_pushes`` untrained
    pushes around it (:func:`between_pushes`); if one of them pays the cost's Gamma,
    the push's next cheapest distinct values are tried, up to ``candidates``. The first
    that pays it on none is stored (else, with ``borrow``, the cheapest of its
    neighbours' that does, :func:`_borrow`; else the one that pays it least often, then
    the cheapest). Rounds of candidates run in parallel over the pushes."""
    from fallbench.core.executor import map_tasks
    from fallbench.learn.tasks import run_trial

    by_job = {r.job: r for r in results}
    learned_jobs = [r.job for r in results if r.unused is None]
    check = spec.robust_check
    n, along = check.candidates, tuple(check.along)
    around = {job: neighbours(job, learned_jobs, along) for job in learned_jobs}
    between = {job: between_pushes(job, learned_jobs, check.between_pushes, scenario.seed)
               if check.between_pushes else [] for job in learned_jobs}
    todo = {job: distinct_cheapest(by_job[job], states[job.key].names, n)
            for job in learned_jobs if around[job] or between[job]}
    tried: dict[Job, list[dict]] = {job: [] for job in todo}

    def checks(job: Job, params: dict) -> list[tuple]:
        """The episodes that judge ``params``, learned for ``job``: its neighbours and
        the pushes between."""
        items = [((job, other), _trial_on(scenario, spec, states, by_job, params, job,
                                          other)[1]) for other in around[job]]
        key = by_job[job].trials[0]["info"]["key"]
        return items + [((job, other), _untrained_trial(scenario, spec, states[job.key], key,
                                                        params, other))
                        for other in between[job]]

    def run(items: list[tuple], values: dict | None = None) -> dict:
        """{group: {push key: its cost and whether it paid Gamma}} of ``items``
        (``((group, push), task)``); each whole result goes into ``values`` too."""
        costs: dict = {}
        for (group, other), ok, value in map_tasks(executor, run_trial, items):
            if not ok:
                label = (group.key if isinstance(group, Job)
                         else f"{group[0].key} with {group[1].key}'s values")
                raise LearningFailed(f"{label}: the robust check on {other.key}: "
                                     f"{type(value).__name__}: {value}")
            costs.setdefault(group, {})[other.key] = {
                "cost_N": value["cost"], "gamma": value["parts"]["penalty_N"] > 0}
            if values is not None:
                values[(group, other)] = value
        return costs

    def holds(candidate: dict) -> bool:
        return not any(c["gamma"] for c in candidate["neighbours"].values())

    rank = dict.fromkeys(todo, 0)
    while rank:
        costs = run([item for job, k in rank.items()
                     for item in checks(job, todo[job][k]["params"])])
        for job in list(rank):
            tried[job].append({"trial": todo[job][rank[job]]["trial"],
                               "cost_N": todo[job][rank[job]]["cost"],
                               "neighbours": dict(sorted(costs.get(job, {}).items()))})
            if holds(tried[job][-1]) or rank[job] + 1 >= len(todo[job]):
                del rank[job]
            else:
                rank[job] += 1
    extra: dict[Job, list[dict]] = {}
    if check.borrow:
        extra = _borrow(tried, around, by_job, holds, checks, run,
                        check.borrow_max_cost_ratio,
                        lambda job, params, other: _trial_on(scenario, spec, states, by_job,
                                                             params, other, job))
    return [dataclasses.replace(res, trials=res.trials + extra.get(res.job, []),
                                robust=tried[res.job]) if res.job in tried else res
            for res in results]


def _borrow(tried: dict, around: dict, by_job: dict, holds, checks, run,
            max_cost_ratio: float | None, moved) -> dict[Job, list[dict]]:
    """``robust_check.borrow``: each push none of whose candidates held tries the values
    stored for each of its neighbours whose stored values hold (moved with its key), on
    itself and on its checks; the cheapest that holds, if it costs at most
    ``max_cost_ratio`` times the push's cheapest trial, is then stored
    (:attr:`JobResult.best`). Returns the trials to append to each push (marked with
    ``neighbour``, the push whose values they ran); ``tried`` gets their checks."""
    # What each push stores after its own candidates (``tried`` changes only below).
    stored = {job: dataclasses.replace(by_job[job], robust=candidates).best
              for job, candidates in tried.items()}
    holding = {job for job, candidates in tried.items()
               if any(holds(c) and c["trial"] == stored[job]["trial"] for c in candidates)}
    pairs = [(job, donor) for job in tried if job not in holding
             for donor in around[job] if donor in holding]
    values, items = {}, []
    for job, donor in pairs:  # the values on the push itself, then on its checks
        values[(job, donor)], task = moved(job, stored[donor]["params"], donor)
        items.append((((job, donor), job), task))
        items += [(((job, donor), other), t) for (_, other), t in
                  checks(job, values[(job, donor)])]
    results: dict = {}
    costs = run(items, results)
    extra: dict[Job, list[dict]] = {}
    for job, donor in pairs:
        own = results[((job, donor), job)]
        trial = len(by_job[job].trials) + len(extra.setdefault(job, []))
        extra[job].append({"trial": trial, "u": None, "neighbour": donor.key,
                           "params": values[(job, donor)], **own})
        if max_cost_ratio is None or own["cost"] <= max_cost_ratio * by_job[job].cheapest["cost"]:
            tried[job].append({"trial": trial, "cost_N": own["cost"], "from": donor.key,
                               "neighbours": dict(sorted(costs[(job, donor)].items()))})
    return extra


# Stores --------------------------------------------------------------------------------
def store_from_results(robot, engine: str, spec: LearningSpec, results: list[JobResult],
                       manager=None) -> ParameterStore:
    """The store of one engine's jobs: per push, its key and its best trial's values."""
    from fallbench.core.plugins import get_plugin_manager

    pm = manager or get_plugin_manager()
    cls = pm.controller(spec.controller)
    contract = cls.learnable_for(cls.resolved_params(robot, spec.controller_params))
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
    # (learning.mirror with offsets is refused when the scenario is checked)
    learned = {_mirror_key(r.job.push_N, r.job.angle_deg): r for r in results
               if r.unused is None}
    for res in results:
        if res.unused is not None:
            continue  # not learned: nothing to store
        first, best = res.trials[0], res.best
        provenance = {"engine": engine, "robot": robot.name, "learner": spec.learner,
                      "trials": len(res.trials) - 1, "best_trial": best["trial"],
                      "cost_before_N": first["cost"], "cost_after_N": best["cost"],
                      "cost": spec.cost.model_dump()}
        mirror = (learned.get(_mirror_key(res.job.push_N, -res.job.angle_deg))
                  if spec.mirror else None)
        if mirror is not None and mirror.best["cost"] < best["cost"]:
            best = mirror.best
            provenance.update(mirrored_from=push_key(mirror.job.push_N, mirror.job.angle_deg),
                              cost_after_N=best["cost"], own_cost_after_N=res.best["cost"])
        if best.get("neighbour"):  # (the mirror image's, where it was mirrored)
            provenance["from_neighbour"] = best["neighbour"]
        if res.robust is not None:  # learning.robust_check
            provenance["robust_check"] = res.robust
            if res.best["trial"] != res.cheapest["trial"]:
                provenance["cheapest_cost_N"] = res.cheapest["cost"]
        store.add(push_key(res.job.push_N, res.job.angle_deg), first["info"]["key"],
                  best["params"], push_N=res.job.push_N, angle_deg=res.job.angle_deg,
                  provenance=provenance)
    return store


def _mirror_key(push_N: float, angle_deg: float) -> tuple[float, float]:
    """A push, its angle in [0, 360) (so that 90 and -270 deg are one push)."""
    return float(push_N), round(float(angle_deg) % 360.0, 9)
