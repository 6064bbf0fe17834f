"""The momentum controller: its QP (statics, torque limits, soles), balance against a
100 N push on every engine, and auto's switching rule with its record."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.run.runner import EpisodeRunner

try:  # its generic build, as the controller loads it (momentum_qp.proxsuite_module)
    from fallbench_controllers.momentum_qp import proxsuite_module

    proxsuite_module()
except ImportError:
    pytest.skip("proxsuite is not installed", allow_module_level=True)

MANAGER = PluginManager()
ENGINES = [n for n in ("mujoco", "pybullet", "dart")
           if n in MANAGER.registry("simulator").entries
           and MANAGER.registry("simulator").get(n).available]


def run(engine: str, controllers: list, push_N: float, duration_s: float,
        angle_deg: float = 0.0) -> dict:
    sc = Scenario.model_validate(dict(
        name="t", robot="fullsize", simulators=[engine], controllers=controllers,
        timestep_s=0.001, settle_s=0.5, duration_s=duration_s,
        push=dict(duration_s=0.1, magnitudes_N=[push_N], angles_deg=[angle_deg])))
    runner = EpisodeRunner(sc)
    return {spec.controller.display: runner.run(spec).row for spec in sc.episodes()}


@pytest.fixture(scope="module")
def wbc(robot):
    from fallbench.physics.kinematics import kinematics_for
    from fallbench_controllers.momentum_qp import WholeBodyQP

    kin = kinematics_for(robot)
    feet = {side: robot.role_links(f"{side}_foot") for side in ("left", "right")}
    return WholeBodyQP(kin, feet)


def test_sole_corners_are_the_foot_box_bottom(wbc):
    """The full-size sole: box 0.19 x 0.11 x 0.04 at (0.01, 0, -0.05) in the foot frame."""
    _, corners = wbc.feet["left"]
    assert np.allclose(sorted(set(np.round(corners[:, 0], 6))), [-0.085, 0.105])
    assert np.allclose(sorted(set(np.round(corners[:, 1], 6))), [-0.055, 0.055])
    assert np.allclose(corners[:, 2], -0.07)


def test_model_quantities_match_pinocchio(wbc):
    """After update: the centroidal momentum, CoM and mass equal pinocchio's own
    (a moving, tilted robot; h_G once came about a stale CoM)."""
    import pinocchio as pin

    rng = np.random.default_rng(0)
    q = wbc.kin.standing_q()
    q[7:] += rng.normal(0.0, 0.2, wbc.nv - 6)
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.1, -0.2, 0.3)).coeffs()
    v = rng.normal(0.0, 0.5, wbc.nv)
    wbc.update(q, v)
    data = wbc.model.createData()
    h = pin.computeCentroidalMomentum(wbc.model, data, q, v)
    assert np.allclose(wbc.hg, np.r_[h.linear, h.angular], atol=1e-9)
    assert np.allclose(wbc.com, data.com[0], atol=1e-12)
    assert wbc.mass == pytest.approx(55.0, rel=1e-3)


def test_standing_statics(wbc, robot):
    """Standing still and asking for no momentum change: the feet carry m g, the
    accelerations vanish, the torques are inside the limits."""
    from fallbench_controllers.momentum_qp import Task

    q = wbc.kin.standing_q()
    v = np.zeros(wbc.nv)
    wbc.update(q, v)
    task = Task("momentum", wbc.Ag, -wbc.dAg_v, 1.0)
    sol = wbc.solve(("left", "right"), [task])
    assert sol.status == "solved"
    fz = sum(f[:, 2].sum() for f in sol.forces.values())
    assert abs(fz - wbc.mass * 9.81) < 1e-3 * wbc.mass * 9.81
    assert np.abs(sol.qdd).max() < 1e-2  # rad/s^2
    assert np.all(np.abs(sol.tau) <= wbc.effort * wbc.torque_margin + 1e-6)
    for f in sol.forces.values():  # inside the friction pyramids
        assert np.all(np.abs(f[:, :2]) <= wbc.mu * f[:, 2:3] + 1e-6)


def test_torque_limits_hold_against_an_impossible_task(wbc, robot):
    """Asking a shoulder for 1e4 rad/s^2 needs far more than its effort: the QP keeps
    every torque at or inside its limit (without the limits it asks for more)."""
    from fallbench_controllers.momentum_qp import Task

    q = wbc.kin.standing_q()
    wbc.update(q, np.zeros(wbc.nv))
    joint = robot.joint("left_arm", "shoulder_pitch")
    A = np.zeros((1, wbc.nv))
    A[0, 6 + wbc.joint_names.index(joint)] = 1.0
    tasks = [Task("momentum", wbc.Ag, -wbc.dAg_v, 1.0), Task("arm", A, np.r_[1e4], 1.0)]
    sol = wbc.solve(("left", "right"), tasks)
    limit = wbc.effort * wbc.torque_margin
    assert np.all(np.abs(sol.tau) <= limit * (1 + 1e-4))
    margin = wbc.torque_margin
    try:  # the same without the limits asks for more than the effort
        wbc.torque_margin = 1e6
        wbc._qps.clear()  # a fresh solver, not one warm-started at the limits
        wbc._initialised.clear()
        free = wbc.solve(("left", "right"), tasks)
    finally:
        wbc.torque_margin = margin
        wbc._qps.clear()
        wbc._initialised.clear()
    assert np.abs(free.tau / wbc.effort).max() > 1.5


def test_reset_empties_the_solvers_instead_of_rebuilding_them(wbc):
    """Issue 15: a new proxsuite solver (AVX builds) rounds differently depending on
    where its buffers lie in memory, so ``reset`` keeps the solvers and empties them:
    after it, the same QPs give the same solutions, bit for bit, as from new solvers."""
    from fallbench_controllers.momentum_qp import Task

    rng = np.random.default_rng(1)
    q = wbc.kin.standing_q()
    v = rng.normal(0.0, 0.3, wbc.nv)
    wbc.reset()
    wbc._qps.clear()  # new solvers: the reference
    wbc.update(q, v)

    def episode():
        out = []
        for k in range(4):  # warm-started from the one before
            task = Task("momentum", wbc.Ag, -wbc.dAg_v + 10.0 * k, 1.0)
            out.append(wbc.solve(("left", "right"), [task]).qdd)
        return out

    first = episode()
    solvers = dict(wbc._qps)
    wbc.reset()
    wbc.update(q, v)
    assert all(wbc._qps.get(c) is qp for c, qp in solvers.items())
    again = episode()
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))


def test_every_episode_of_a_process_is_the_same_the_first_too():
    """Issue 15: the same stepping push four times in one process, memory allocated in
    between (new solvers landed elsewhere and rounded differently: the first episode
    of a process differed from the later ones), gives the same motion."""
    sc = Scenario.model_validate(dict(
        name="t", robot="fullsize", simulators=["mujoco"],
        controllers=[{"name": "momentum", "params": {"mode": "step"}}],
        timestep_s=0.001, settle_s=0.5, duration_s=0.2,
        push=dict(duration_s=0.1, magnitudes_N=[260.0], angles_deg=[20.0])))
    runner = EpisodeRunner(sc)
    spec = sc.episodes()[0]
    keep, runs = [], []
    for i in range(4):
        keep += [np.empty(3 + 5 * i + 2 * j) for j in range(40 * i)]  # move the heap on
        runs.append(runner.run(spec, link_poses=False).record["joint_pos_rad"])
    assert all(np.array_equal(runs[0], r) for r in runs[1:])


_ONE_EPISODE = """
import hashlib, sys
import numpy as np
from fallbench.config.scenario import Scenario
from fallbench.run.runner import EpisodeRunner
from fallbench_controllers.momentum_qp import proxsuite_build
keep = [np.empty(int(sys.argv[1]) + 7 * j) for j in range(int(sys.argv[1]))]  # the heap
sc = Scenario.model_validate(dict(
    name="t", robot="fullsize", simulators=["mujoco"],
    controllers=[{"name": "momentum", "params": {"mode": "step"}}],
    timestep_s=0.001, settle_s=0.5, duration_s=0.3,
    push=dict(duration_s=0.1, magnitudes_N=[260.0], angles_deg=[20.0])))
q = EpisodeRunner(sc).run(sc.episodes()[0], link_poses=False).record["joint_pos_rad"]
print(proxsuite_build(), hashlib.sha256(q.tobytes()).hexdigest())
"""


def test_two_processes_give_the_same_episode():
    """Issue 15: proxsuite's vectorised builds rounded by the addresses of a solver's
    buffers, so two processes (two workers, a sweep run twice) could disagree on a
    stepping push; the controller loads its generic build, the same bits anywhere."""
    import subprocess
    import sys

    outs = {subprocess.run([sys.executable, "-c", _ONE_EPISODE, str(n)], check=True,
                           capture_output=True, text=True).stdout.split()[-2:][1]
            for n in (0, 311)}
    assert len(outs) == 1


@pytest.mark.parametrize("engine", ENGINES)
def test_balance_survives_a_100N_push(engine):
    """100 N for 0.1 s from behind: still standing 1 s later, feet only on the ground,
    balancing without a step, every torque within its effort limit (commanded and
    applied)."""
    row = run(engine, [{"name": "momentum", "params": {"mode": "balance"}}], 100.0, 1.0)
    row = row["momentum"]
    assert row["status"] == "ok", row["error"]
    assert row["first_contact_body"] == "", row["contact_order"]
    assert row["landing_as_intended"] == "yes", row["landing_detail"]
    assert row["final_com_height_m"] > 0.97 * row["initial_com_height_m"]
    info = json.loads(row["controller_info"])
    assert info["modes"] == [["balance", 0.0]]
    assert info["max_command_torque_fraction"] <= 1.0
    assert row["peak_joint_torque_fraction"] <= 1.0
    assert info["qp_status"] == {"solved": info["control_steps"]}


def test_auto_records_its_regimes_and_the_rule(robot):
    """auto at 300 N: the capture point is beyond the step's reach at the trigger, so the tripod,
    with the kinematic tripod's learnable key; at 100 N it balances throughout."""
    rows = run("mujoco", [{"name": "momentum", "label": "auto",
                           "params": {"mode": "auto", "parameters": "initial"}}], 300.0, 0.2)
    info = json.loads(rows["auto"]["controller_info"])
    assert [m for m, _ in info["modes"]][:2] == ["balance", "tripod"]
    assert info["modes"][1][1] == pytest.approx(0.6)  # the trigger: the push's end
    assert info["switch"]["chose"] == "tripod"
    assert info["switch"]["capture_reach_m"] > info["switch"]["step_reach_m"]
    assert len(info["key"]) == 2 and set(info["params"]) == set(
        MANAGER.controller("momentum").learnable.names)
    assert rows["auto"]["swing_foot"] == robot.link("right_foot")


def test_auto_sends_an_angled_fall_to_the_tripod_not_a_step():
    """260 N at 30 deg with the step's reach stretched to 0.1 m: the capture point is
    within it, but the fall runs 22 deg off straight ahead, where the step regime
    recovered nothing: the tripod, a real one."""
    rows = run("mujoco", [{"name": "momentum", "label": "auto", "params": {
        "mode": "auto", "parameters": "initial", "step_reach_m": 0.1}}],
        260.0, 2.0, angle_deg=30.0)
    row = rows["auto"]
    info = json.loads(row["controller_info"])
    switch = info["switch"]
    assert switch["capture_reach_m"] <= switch["step_reach_m"]
    assert switch["fall_direction_deg"] > 18.0 and switch["chose"] == "tripod"
    assert row["landing_as_intended"] == "yes", row["landing_detail"]
    assert row["final_com_height_m"] > 0.5 * row["initial_com_height_m"]


def test_auto_recovers_220_N_and_gives_the_papers_240_N_at_30_deg_to_the_tripod():
    """The boundary of the issue: the largest push to recover (220 N, the forward one
    has the largest reach) balances and stands; the paper's smallest fall with the
    smallest reach (240 N at 30 deg, which balance alone would hold) goes to the
    tripod at the trigger, and lands a real one."""
    auto = [{"name": "momentum", "label": "auto",
             "params": {"mode": "auto", "parameters": "initial"}}]
    row = run("mujoco", auto, 220.0, 2.0)["auto"]
    info = json.loads(row["controller_info"])
    assert info["rule_at_trigger"]["chose"] == "balance"
    assert [m for m, _ in info["modes"]] == ["balance"]
    assert row["first_contact_body"] == "", row["contact_order"]
    assert row["final_com_height_m"] > 0.95 * row["initial_com_height_m"]
    row = run("mujoco", auto, 240.0, 2.0, angle_deg=30.0)["auto"]
    info = json.loads(row["controller_info"])
    assert info["switch"]["chose"] == "tripod" and info["switch"]["t_s"] == pytest.approx(0.6)
    assert info["switch"]["capture_reach_m"] > info["switch"]["step_reach_m"]
    assert row["landing_as_intended"] == "yes", row["landing_detail"]
    assert row["final_com_height_m"] > 0.5 * row["initial_com_height_m"]


def test_an_uncaptured_step_braces_on_the_arms():
    """After a reactive step, a capture point outside the new support polygon by more
    than brace_capture_outside_m: the arms go out and the joints lock (here forced with
    a limit below anything a landing gives, on a 250 N push that steps with the step's
    reach stretched to 0.1 m)."""
    rows = run("mujoco", [{"name": "momentum", "label": "auto", "params": {
        "mode": "auto", "parameters": "initial", "step_reach_m": 0.1,
        "brace_capture_outside_m": 1e-9}}],
        250.0, 1.2)
    info = json.loads(rows["auto"]["controller_info"])
    modes = [m for m, _ in info["modes"]]
    assert modes == ["balance", "step", "brace", "tripod_lock"], modes
    assert info["brace"]["capture_outside_m"] > 1e-9
    assert info["regime"] == "tripod"


def test_balance_gives_up_once_a_sole_tilts(robot):
    """Balance at 280 N, a push it cannot hold: once a sole has rotated 20 deg off the
    floor the controller stops solving QPs (its contact model is gone) and holds the
    standing posture, before any other link lands."""
    row = run("mujoco", [{"name": "momentum", "params": {"mode": "balance"}}], 280.0, 2.0)
    row = row["momentum"]
    info = json.loads(row["controller_info"])
    assert [m for m, _ in info["modes"]] == ["balance", "hold"]
    assert "sole tilted" in info["gave_up_because"], info["gave_up_because"]
    t_gave_up = info["gave_up_s"]
    assert t_gave_up < row["first_contact_time_s"] + 0.5  # the push starts at 0.5 s
    assert info["control_steps"] == pytest.approx(1000 * t_gave_up, abs=2)


def test_balance_gives_up_once_the_fallen_robot_touches_the_ground(robot, monkeypatch):
    """Without the tilt rule, the same push: the controller gives up when a link other
    than the feet touches the ground, rather than balancing a robot on the floor."""
    import fallbench_controllers.momentum as momentum

    monkeypatch.setattr(momentum, "FOOT_TILT_GIVE_UP_DEG", 180.0)
    row = run("mujoco", [{"name": "momentum", "params": {"mode": "balance"}}], 280.0, 2.0)
    row = row["momentum"]
    info = json.loads(row["controller_info"])
    assert [m for m, _ in info["modes"]] == ["balance", "hold"]
    feet = set(robot.role_links("left_foot") + robot.role_links("right_foot"))
    link = info["gave_up_because"].split()[0]
    assert link in robot.link_names and link not in feet
    t_gave_up = info["gave_up_s"]
    assert row["first_contact_time_s"] + 0.5 == pytest.approx(t_gave_up, abs=0.0015)
    assert info["control_steps"] == pytest.approx(1000 * t_gave_up, abs=2)


def test_learnable_contract_is_the_tripods():
    from fallbench_controllers.tripod import SIX

    assert MANAGER.controller("momentum").learnable is SIX


def test_auto_goes_to_the_tripod_when_a_sole_tilts_while_balancing(monkeypatch):
    """auto keeps balancing a push whose GFPE it judges within reach; if a sole then
    tilts past the limit (forced here with a limit of 1 deg and balance's reach
    stretched), balance cannot hold it: the tripod, not a give-up."""
    import fallbench_controllers.momentum as momentum

    monkeypatch.setattr(momentum, "FOOT_TILT_GIVE_UP_DEG", 1.0)
    rows = run("mujoco", [{"name": "momentum", "label": "auto", "params": {
        "mode": "auto", "parameters": "initial", "balance_reach_m": 1.0}}], 280.0, 1.5)
    info = json.loads(rows["auto"]["controller_info"])
    modes = [m for m, _ in info["modes"]]
    assert modes[:2] == ["balance", "tripod"], modes
    assert "sole tilted" in info["switch"]["why"] and "gave_up_s" not in info


def test_the_momentum_report_counts_the_balanced_pushes_when_the_smallest_falls():
    """A run of the paper's pushes only (240-360 N, all tripods) says how many balanced,
    not that 'not every push of the smallest' did."""
    from fallbench_controllers.momentum_report import _up_to

    assert _up_to(200.0, 50.0, "balanced", 23, 45) == "every push up to 200 N balanced"
    assert _up_to(0.0, 240.0, "balanced", 0, 21) == (
        "balanced 0 of 21 pushes (the smallest, 240 N, not at every angle)")
