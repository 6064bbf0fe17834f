"""The momentum controller's control step against the kinematic tripod's, and the
episode speed of both (MuJoCo, full-size robot, a 280 N push, 3 s), and the momentum
controller balancing: at 150 N, a push it holds, and at 280 N, one it falls from (its QP
then works against torque limits and a lifting foot until it gives up).

The control step is the wall time of ``Controller.command`` (state read, QP or IK,
command), the mean over an episode, and for the momentum controller also its thread's
CPU time (less sensitive to other jobs on the machine); the episode time includes the
engine. Both controllers run in the same test, so their ratio holds on any machine; the
goal for the momentum controller's step is at most 0.5 ms (docs/momentum.md). The
kinematic tripod's ``command`` returns at once between its 5 ms IK updates and stops
being called once it locks (492 calls against the momentum tripod's 939).
"""

from __future__ import annotations

import time

import pytest

from fallbench.config.scenario import Scenario
from fallbench.run.runner import EpisodeRunner

try:  # its generic build, as the controller loads it (momentum_qp.proxsuite_module)
    from fallbench_controllers.momentum_qp import proxsuite_module

    proxsuite_module()
except ImportError:
    pytest.skip("proxsuite is not installed", allow_module_level=True)
pytest.importorskip("placo")

CONTROLLERS = [{"name": "tripod", "params": {"parameters": "initial"}},
               {"name": "momentum", "params": {"mode": "tripod", "parameters": "initial"}},
               {"name": "momentum", "label": "momentum_balance", "params": {"mode": "balance"}}]
SCENARIO = Scenario.model_validate(dict(
    name="bench", robot="fullsize", simulators=["mujoco"], controllers=CONTROLLERS,
    timestep_s=0.001, settle_s=0.5, duration_s=3.0,
    push=dict(duration_s=0.1, magnitudes_N=[150, 280], angles_deg=[0])))
#: which controller runs at which push
RUNS = {("tripod", 280.0), ("momentum", 280.0), ("momentum_balance", 150.0),
        ("momentum_balance", 280.0)}


def _timed_controller(runner, controller_spec):
    """The episode's controller with its ``command`` timed."""
    controller = runner.pm.controller(controller_spec.name)(runner.robot,
                                                            controller_spec.params)
    command = controller.command
    controller.calls, controller.command_s = 0, 0.0

    def timed(t_s, sim):
        t0 = time.perf_counter()
        out = command(t_s, sim)
        controller.command_s += time.perf_counter() - t0
        controller.calls += 1
        return out

    controller.command = timed
    return controller


def test_momentum_control_step_against_the_tripod(benchmark):
    runner = EpisodeRunner(SCENARIO)
    made = {}
    runner.controller = lambda cs: made.setdefault(cs.display, _timed_controller(runner, cs))
    out = {}

    def episodes():
        made.clear()
        for spec in SCENARIO.episodes():
            if (spec.controller.display, spec.push_N) not in RUNS:
                continue
            made.pop(spec.controller.display, None)
            t0 = time.perf_counter()
            row = runner.run(spec, link_poses=False).row
            c = made[spec.controller.display]
            out[f"{spec.controller.display} {spec.push_N:g} N"] = {
                "episode_s": time.perf_counter() - t0,
                "command_ms": 1e3 * c.command_s / max(c.calls, 1),
                "commands": c.calls, "status": row["status"],
                # the momentum controller's own count: its thread's CPU time a step
                "control_step_cpu_ms": c.info.get("control_step_cpu_ms")}

    benchmark.pedantic(episodes, rounds=1, iterations=1)
    tripod, momentum = out["tripod 280 N"], out["momentum 280 N"]
    benchmark.extra_info.update(out)
    benchmark.extra_info["command_ratio_momentum_to_tripod"] = (
        momentum["command_ms"] / tripod["command_ms"])
    benchmark.extra_info["episode_ratio_momentum_to_tripod"] = (
        momentum["episode_s"] / tripod["episode_s"])
    for name, values in out.items():
        cpu = values["control_step_cpu_ms"]
        print(f"{name}: {values['command_ms']:.3f} ms a control step over "
              f"{values['commands']} calls (QP step CPU {cpu} ms), episode "
              f"{values['episode_s']:.2f} s")
    assert all(v["status"] == "ok" for v in out.values())
