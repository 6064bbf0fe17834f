"""PyBullet and DART: one episode through fallbench against a bare loop on the same model.

Neither engine has a faster joint PD that is the same control law as fallbench's
(PyBullet's ``PD_CONTROL`` is the same explicit law, evaluated joint by joint by a
server plugin through pybullet's own client API, and slower, benchmarks/README.md;
DART's ``SERVO`` is a velocity servo), so the
bare loop is the least a user must write to run this model: per engine step, the PD
torque from the state (numpy), one call to set the torques, the engine step, one call
to read the joints back, and the push. Same simulator instance (model, settings,
substeps), same start state, gains, step count and push as the fallbench episode.
What fallbench adds on top: contact forces every engine step, per-step recording,
DART's implicit-damping correction, the controller, push schedule and divergence checks.

``test_bench_engines.py`` gives the other view: the time inside the engine's own step
function against the whole loop, for the same episode.
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.run.push import push_force_W
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()
N_SETTLE, N_PUSH, N_STEPS = 500, 100, 3500  # steps at 1 ms: 0.5 s settle + 3.0 s


def scenario(engine: str) -> Scenario:
    return Scenario.model_validate(dict(
        name="bench", robot="fullsize", simulators=[engine], controllers=["none"],
        timestep_s=0.001, settle_s=0.5, duration_s=3.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0])))


def _start(engine: str):
    sc = scenario(engine)
    runner = EpisodeRunner(sc)
    spec = sc.episodes()[0]
    sim = runner.simulator(engine)
    command = runner.controller(spec.controller).reset(sim)
    return runner, spec, sim, command


def _pybullet_bare(runner, spec, sim, command):
    import pybullet

    c, body, jidx = sim.client, sim.body, sim._jidx
    trunk = sim._link_index[runner.robot.link("trunk")]
    kp = np.asarray(command.kp_Nm_per_rad, float)
    # the simulator's own law with every subtree off the floor: with pd_integration:
    # implicit, kd and the URDF damping of the joints it treats integrated backward
    sim.apply(command)
    kd, passive = sim.damping_gains(frozenset())
    if passive is not None:
        kd = kd + passive
    q_des = np.asarray(command.q_des_rad, float)
    effort = sim._effort
    force = push_force_W(spec.push_N, spec.angle_deg).tolist()
    set_motors, step, joint_states = c.setJointMotorControlArray, c.stepSimulation, c.getJointStates
    link_state, apply_force = c.getLinkState, c.applyExternalForce

    def episode():
        sim.reset(runner.base_height_m)
        for k in range(N_STEPS):
            pushing = N_SETTLE <= k < N_SETTLE + N_PUSH
            for _ in range(sim._n_sub):
                js = joint_states(body, jidx)
                q = np.array([s[0] for s in js])
                qd = np.array([s[1] for s in js])
                tau = np.clip(kp * (q_des - q) - kd * qd, -effort, effort)
                set_motors(body, jidx, pybullet.TORQUE_CONTROL, forces=tau.tolist())
                if pushing:
                    com = link_state(body, trunk, computeForwardKinematics=1)[0]
                    apply_force(body, trunk, force, com, pybullet.WORLD_FRAME)
                step()
        return c.getBasePositionAndOrientation(body)[0][2]

    return episode


def _dart_bare(runner, spec, sim, command):
    skel, world, j = sim.skeleton, sim.world, sim._j
    kp = np.asarray(command.kp_Nm_per_rad, float)
    kd = np.asarray(command.kd_Nms_per_rad, float)
    c0 = kp * np.asarray(command.q_des_rad, float)
    effort = sim._effort
    trunk = skel.getBodyNode(runner.robot.link("trunk"))
    force = push_force_W(spec.push_N, spec.angle_deg)
    forces = np.zeros(skel.getNumDofs())

    def episode():
        sim.reset(runner.base_height_m)
        sim.apply(command)  # kd held implicitly in the joints' damping, as fallbench does
        offset = trunk.getLocalCOM()
        for k in range(N_STEPS):
            q, qd = skel.getPositions()[j], skel.getVelocities()[j]
            forces[j] = np.clip(c0 - kp * q - kd * qd, -effort, effort) + kd * qd
            skel.setForces(forces)
            if N_SETTLE <= k < N_SETTLE + N_PUSH:
                trunk.addExtForce(force, offset, False, True)
            world.step()
        return skel.getPositions()[5]

    return episode


BARE = {"pybullet": _pybullet_bare, "dart": _dart_bare}
ENGINES = [e for e in BARE if MANAGER.registry("simulator").get(e).available]


@pytest.mark.parametrize("engine", ENGINES)
def test_loop_vs_bare_loop(benchmark, engine):
    """Alternate the two loops, one pair per round, so that a slow spell of this noisy
    machine hits both; report the median of each and their ratio."""
    benchmark.group = f"episode-{engine}"
    runner, spec, sim, command = _start(engine)
    bare = BARE[engine](runner, spec, sim, command)
    times: dict[str, list[float]] = {"bare": [], "fallbench": []}

    def pair():
        t0 = time.perf_counter()
        base_height_m = bare()
        t1 = time.perf_counter()
        record, status, _ = runner._simulate(sim, runner.controller(spec.controller), spec)
        t2 = time.perf_counter()
        assert base_height_m < 0.3  # the bare loop's robot fell too
        assert status == "ok" and record.n == N_STEPS
        times["bare"].append(t1 - t0)
        times["fallbench"].append(t2 - t1)

    benchmark.pedantic(pair, rounds=5, warmup_rounds=1)
    bare_s = statistics.median(times["bare"][1:])  # the warm-up round is the first
    loop_s = statistics.median(times["fallbench"][1:])
    benchmark.extra_info.update({"bare_ms": round(bare_s * 1e3, 1),
                                 "fallbench_ms": round(loop_s * 1e3, 1),
                                 "ratio": round(bare_s / loop_s, 3)})
