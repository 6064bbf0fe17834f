"""The function executors run for one learning trial."""

from __future__ import annotations

import json


def trial0_parameters(spec) -> str:
    """What trial 0 runs (``learning.start``): ``initial`` values, or ``learned`` ones
    (the robot's store); later trials give every learnable value explicitly."""
    return "learned" if spec.start == "store" else "initial"


def run_trial(args) -> dict:
    """``(scenario, learning spec, job, params)`` -> the trial's cost, its parts, metrics.

    ``params`` are the learnable values to try (empty for trial 0, which runs the
    controller's initial values and reports the push's lookup key)."""
    from fallbench.config.scenario import ControllerSpec, EpisodeSpec
    from fallbench.learn.cost import trial_cost
    from fallbench.run.tasks import runner_for

    scenario, spec, job, params = args
    runner = runner_for(scenario)
    ctrl = ControllerSpec(name=spec.controller, params={
        **spec.controller_params, "parameters": trial0_parameters(spec), **params})
    ep = EpisodeSpec(job.engine, ctrl, job.push_N, job.angle_deg, scenario.timesteps_s[0])
    result = runner.run(ep, link_poses=False,  # no recording: no link poses
                        end_at_rest=spec.end_at_rest)
    cost, parts = trial_cost(result.row, result.per_link, runner.robot, spec.cost,
                             runner.standing_com_m)
    info = json.loads(result.row["controller_info"] or "{}")
    keep = ["status", "error", "landing_as_intended", "params_source"]
    keep += [m.column for m in runner.pm.metrics() if m.trial]
    return {"cost": cost, "parts": parts, "info": info,
            "metrics": {k: result.row.get(k) for k in keep}}
