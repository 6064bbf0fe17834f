"""``learning.holdout``: the stores a learning run wrote, run on pushes it did not train on.

Each held-out push runs twice per engine, with the controller's initial values and with
the new store (``parameters: learned``, ``store:`` the run's own file, so the values are
looked up by the push's key as for any untrained push), as learning trials: the same
episode settings and cost, but always the scenario's whole duration (``end_at_rest``
off: a landing that comes to rest for a moment and then tips over counts as it would in
``fallbench run``). A learned store that only fits its own pushes shows here as a
held-out cost above the initial values' (a landing the cost's Gamma penalises)."""

from __future__ import annotations

from pathlib import Path


def holdout_rows(scenario, spec, stores: dict[str, Path], executor) -> list[dict]:
    """Per engine (of ``stores``: engine -> the run's store file) and held-out push: the
    cost at the initial values and with the store, what the landing was, and where the
    values came from."""
    from fallbench.core.executor import map_tasks
    from fallbench.learn.jobs import Job, LearningFailed
    from fallbench.learn.tasks import run_trial

    hold = spec.holdout
    spec = spec.model_copy(update={"end_at_rest": None})  # the whole episode
    jobs = [Job(engine, float(push_N), float(angle_deg)) for engine in stores
            for push_N in hold.magnitudes_N for angle_deg in hold.angles_deg]

    def values(job: Job) -> dict[str, dict]:  # the controller's parameters, both ways
        return {"initial": {"parameters": "initial"},
                "learned": {"parameters": "learned", "store": str(stores[job.engine])}}

    items = [((job, which), (scenario, spec, job, params)) for job in jobs
             for which, params in values(job).items()]
    done: dict = {}
    for (job, which), ok, value in map_tasks(executor, run_trial, items):
        if not ok:
            raise LearningFailed(f"held-out push {job.key} ({which} values): "
                                 f"{type(value).__name__}: {value}")
        done[(job, which)] = value
    rows = []
    for job in jobs:
        initial, learned = done[(job, "initial")], done[(job, "learned")]
        m = learned["metrics"]
        rows.append({
            "engine": job.engine, "push_N": job.push_N, "angle_deg": job.angle_deg,
            "cost_initial_N": initial["cost"], "cost_learned_N": learned["cost"],
            "ratio": learned["cost"] / initial["cost"] if initial["cost"] else float("nan"),
            "penalty_initial": initial["parts"]["penalty_N"] > 0,
            "penalty_learned": learned["parts"]["penalty_N"] > 0,
            "peak_10ms_learned_N": m.get("peak_force_10ms_N"),
            "final_com_learned_m": m.get("final_com_height_m"),
            "landing_as_intended": m.get("landing_as_intended"),
            "status": m.get("status"),
            "params_source": m.get("params_source"),
        })
    return rows
