"""The directional controller's sideways and backward landings learn their own joint
angles per push (``learning.controller_params: {learn_landing: side}``), into stores of
their own looked up by the GFPE, and a run reads each landing's angles from its store."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.errors import InputError
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()
DIRECTIONAL = MANAGER.controller("directional")


def test_each_landing_has_its_own_contract_and_store():
    from fallbench_controllers.directional import BACK, SIDE, SIX

    robot = MANAGER.robot("fullsize")()
    for landing, contract, store in (("forward", SIX, "directional"),
                                     ("side", SIDE, "directional_side"),
                                     ("backward", BACK, "directional_backward")):
        params = DIRECTIONAL.resolved_params(robot, {"learn_landing": landing})
        assert DIRECTIONAL.learnable_for(params) is contract
        assert DIRECTIONAL.store_name(params) == store
    assert SIDE.names == ("side_hip_flexion_rad", "side_knee_rad", "side_arm_abduction_rad",
                          "side_elbow_flexion_rad")
    # A run may read all three landings' stores: validate checks every one.
    settings = DIRECTIONAL.store_settings(DIRECTIONAL.resolved_params(robot, {}))
    assert [s.learn_landing for s in settings] == ["forward", "side", "backward"]


def test_the_forward_landing_with_compliant_arms_learns_the_compliant_tripods_eight():
    from fallbench_controllers.tripod import SIX_AND_ARMS

    robot = MANAGER.robot("g1")()
    stiff = DIRECTIONAL.resolved_params(robot, {})
    compliant = DIRECTIONAL.resolved_params(robot, {"arms": "compliant"})
    assert DIRECTIONAL.learnable_for(compliant) is SIX_AND_ARMS
    assert DIRECTIONAL.store_name(compliant) == "directional_compliant"
    # The sideways landing holds joint targets: its arms are not compliant.
    side = compliant.model_copy(update={"learn_landing": "side"})
    assert DIRECTIONAL.store_name(side) == "directional_side"
    # Its own store where the robot has one, else the stiff forward landing's six.
    own = DIRECTIONAL.store_file(robot, stiff, "mujoco")
    assert own.is_file() and own.name == "directional-g1-mujoco.json"
    mine = own.with_name("directional_compliant-g1-mujoco.json")
    expected = mine if mine.is_file() else own
    assert DIRECTIONAL.store_file(robot, compliant, "mujoco") == expected


LEARN = """name: side
robot: fullsize
simulators: [mujoco]
controllers: [directional]
timestep_s: 0.001
settle_s: 0.3
duration_s: 2.0
mcap: false
push: {body: trunk, duration_s: 0.1, magnitudes_N: [375], angles_deg: [90]}
learning:
  controller: directional
  controller_params: {learn_landing: side}
  learner: cma
  trials: 3
  cost: {intent_penalty: true, com_penalty: false}
"""


def _side_rows(store: Path | None, angles_deg: list[float]) -> dict:
    params = {"store": str(store)} if store else {}
    scenario = Scenario.model_validate(dict(
        name="dir", robot="fullsize", simulators=["mujoco"],
        controllers=[{"name": "directional", "params": params}], timestep_s=0.001,
        settle_s=0.3, duration_s=2.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[375.0], angles_deg=angles_deg)))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    return {s.angle_deg: runner.run(s).row for s in scenario.episodes()}


def test_fallbench_learn_learns_the_sideways_landing(tmp_path: Path):
    from fallbench.cli import main

    scenario = tmp_path / "side.yaml"
    scenario.write_text(LEARN)
    out = tmp_path / "out"
    assert main(["learn", str(scenario), "--out", str(out), "--workers", "1",
                 "--no-install"]) == 0
    path = out / "learn_cma" / "directional_side-fullsize-mujoco.json"
    store = json.loads(path.read_text())
    assert store["controller"] == "directional"
    assert store["params"] == ["side_hip_flexion_rad", "side_knee_rad",
                               "side_arm_abduction_rad", "side_elbow_flexion_rad"]
    (entry,) = store["entries"]
    assert entry["key"][1] < -0.05  # pushed from its left (90 deg): the GFPE on its right
    lines = [json.loads(x) for x in
             (out / "learn_cma" / "mujoco__375N_90deg.jsonl").read_text().splitlines()]
    trials = [x for x in lines if "trial" in x]
    assert {x["info"]["landing"] for x in trials} == {"side"}
    assert len({json.dumps(x["params"], sort_keys=True) for x in trials}) >= 3

    # A run with that store: the sideways push reads the side store; the forward push
    # (which the store has nothing for) reads the robot's tripod store.
    rows = _side_rows(path, [0.0, 90.0])
    side = json.loads(rows[90.0]["controller_info"])
    assert rows[90.0]["params_source"].startswith("store:directional_side-fullsize-mujoco")
    assert side["params"] == pytest.approx(entry["params"])
    assert side["targets_rad"]  # the learned angles went into its joint targets
    assert rows[0.0]["params_source"].startswith("store:tripod-fullsize-mujoco")


def test_validate_checks_every_landings_store(tmp_path: Path):
    """A sideways store that holds another controller's parameters is refused up front,
    naming the file, even though the scenario never names the side landing."""
    from fallbench.config.validate import check_controller_files

    robot = MANAGER.robot("fullsize")()
    params = DIRECTIONAL.resolved_params(robot, {"parameters": "learned"})
    good = DIRECTIONAL.store_settings(params)
    check_controller_files(DIRECTIONAL, robot, params, "mujoco", "s.yaml", "controllers[0]")
    side = DIRECTIONAL.store_file(robot, good[1], "mujoco")
    assert side.name == "directional_side-fullsize-mujoco.json"
    # The same robot read from a copy of its folder whose side store is a tripod store.
    tripod_store = DIRECTIONAL.store_file(robot, good[0], "mujoco")
    robot.root = tmp_path
    bad = side.relative_to(side.parents[1])  # stores/<file>
    (tmp_path / bad).parent.mkdir(parents=True)
    (tmp_path / bad).write_text(tripod_store.read_text())
    with pytest.raises(InputError, match="directional_side-fullsize-mujoco.json"):
        check_controller_files(DIRECTIONAL, robot, params, "mujoco", "s.yaml",
                               "controllers[0]")


def test_a_push_that_lands_otherwise_is_not_learned(tmp_path: Path, capsys):
    """Learning the sideways angles on pushes of which one falls forward (the tripod lands
    it): that push does not use them; it is left out with one line, and the others are
    learned and stored."""
    from fallbench.cli import main

    scenario = tmp_path / "fwd.yaml"
    scenario.write_text(LEARN.replace("angles_deg: [90]", "angles_deg: [0, 90]"))
    out = tmp_path / "out"
    assert main(["learn", str(scenario), "--out", str(out), "--workers", "1",
                 "--no-install"]) == 0
    printed = capsys.readouterr().out
    assert "not learned: mujoco__375N_0deg does not use side_hip_flexion_rad" in printed
    assert "(it landed forward)" in printed
    store = json.loads((out / "learn_cma" / "directional_side-fullsize-mujoco.json"
                        ).read_text())
    assert [e["id"] for e in store["entries"]] == ["375N_90deg"]
    report = (out / "learn_cma" / "learning.md").read_text()
    assert "- not learned: mujoco__375N_0deg" in report
    lines = (out / "learn_cma" / "mujoco__375N_0deg.jsonl").read_text().splitlines()
    assert len(lines) == 2  # the header and trial 0: nothing more was run


def test_the_cost_can_count_time_at_the_effort_limit():
    """``effort_limit_weight_N_per_s``: a posture held against a saturated motor costs
    per second (a diverged joint-load metric, NaN, counts nothing); ``com_penalty: false``
    drops the low-CoM Gamma."""
    from fallbench.config.learning import CostSpec
    from fallbench.learn.cost import trial_cost

    robot = MANAGER.robot("fullsize")()
    row = {"status": "ok", "final_com_height_m": 0.1, "max_kinetic_energy_J": 0.0,
           "time_at_effort_limit_s": 2.5, "initial_com_height_m": 0.7}
    plain, _ = trial_cost(row, [], robot, CostSpec(), 0.7)
    assert plain == 5000.0  # the CoM ended low
    spec = CostSpec(effort_limit_weight_N_per_s=1000.0, com_penalty=False)
    cost, parts = trial_cost(row, [], robot, spec, 0.7)
    assert parts["effort_limit_N"] == 2500.0 and parts["penalty_N"] == 0.0
    assert cost == 2500.0
    cost, _ = trial_cost({**row, "time_at_effort_limit_s": float("nan")}, [], robot, spec, 0.7)
    assert cost == 0.0


def test_the_cost_can_count_protected_part_hits_and_take_the_largest_peak():
    """``protected_hit_penalty_N``: each protected part hit adds to the cost even when
    Gamma is already paid for a low CoM, so the search can still tell a landing that
    spares the head from one that does not; off by default. ``combine: max`` takes the
    largest weighted peak instead of the sum."""
    from fallbench.config.learning import CostSpec
    from fallbench.learn.cost import trial_cost

    robot = MANAGER.robot("fullsize")()
    row = {"status": "ok", "final_com_height_m": 0.1, "max_kinetic_energy_J": 0.0,
           "initial_com_height_m": 0.7, "protected_part_hits": "2"}
    assert trial_cost(row, [], robot, CostSpec(), 0.7)[0] == 5000.0
    spec = CostSpec(protected_hit_penalty_N=3000.0)
    cost, parts = trial_cost(row, [], robot, spec, 0.7)
    assert parts["protected_hits_N"] == 6000.0 and cost == 11000.0
    # combine: max, the largest weighted peak (the benchmark's peak impact force)
    per_link = [type("Impact", (), {"link": link, "peak_10ms_N": f})()
                for link, f in ((robot.role_links("left_foot")[0], 490.0),
                                (robot.role_links("right_hand")[0], 1590.0))]
    ok = {**row, "final_com_height_m": 0.6, "protected_part_hits": "0"}
    assert trial_cost(ok, per_link, robot, CostSpec(), 0.7)[0] == 2080.0
    assert trial_cost(ok, per_link, robot, CostSpec(combine="max"), 0.7)[0] == 1590.0
    for empty in ("", None, "nan"):
        assert trial_cost({**row, "protected_part_hits": empty}, [], robot, spec,
                          0.7)[0] == 5000.0


def test_a_new_sideways_store_reruns_the_cached_episodes(tmp_path: Path):
    """The results cache keys an episode by every store its controller may read: a
    changed sideways store reruns the directional episodes, the others stay cached."""
    import shutil

    from fallbench.run.cache import episode_key

    robot = MANAGER.robot("fullsize")()
    shutil.copytree(robot.root, tmp_path / "fullsize")
    robot.root = tmp_path / "fullsize"
    scenario = Scenario.model_validate(dict(
        name="dir", robot="fullsize", simulators=["mujoco"],
        controllers=["none", "directional"], timestep_s=0.001, settle_s=0.3, duration_s=2.0,
        push=dict(duration_s=0.1, magnitudes_N=[375], angles_deg=[90])))
    specs = {s.controller.display: s for s in scenario.episodes()}

    def hashes():
        return {k: episode_key(scenario, s, MANAGER, robot) for k, s in specs.items()}

    before = hashes()
    side = robot.root / "stores" / "directional_side-fullsize-mujoco.json"
    side.write_text(side.read_text() + "\n" if side.is_file() else "{}")
    after = hashes()
    assert after["none"] == before["none"]
    assert after["directional"] != before["directional"]


def test_a_forward_landing_is_judged_whatever_the_push_angle():
    """The directional controller lands forward when the fall goes within 50 deg of
    ahead, whatever the push's angle: its verdict is the tripod's landing, never
    'not applicable' (the G1 at 181.86 N from 60 deg falls 48.6 deg off ahead)."""
    scenario = Scenario.model_validate(dict(
        name="g1", robot="g1", simulators=["mujoco"], controllers=["directional"],
        timestep_s=0.001, settle_s=0.5, duration_s=3.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[181.86], angles_deg=[60])))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    row = runner.run(scenario.episodes()[0], link_poses=False).row
    assert json.loads(row["controller_info"])["landing"] == "forward"
    assert row["landing_as_intended"] in ("yes", "no")


def test_a_warm_start_from_a_push_that_was_not_learned_starts_cold(tmp_path: Path):
    """With ``warm_start: first_simulator``, a push whose first-engine job did not use the
    parameters (it landed otherwise there) is learned cold on the other engine."""
    import yaml

    from fallbench.config.scenario import ControllerSpec, EpisodeSpec
    from fallbench.learn.jobs import Job, JobState
    from fallbench.run.cache import episode_config
    from fallbench_controllers.directional import SIDE, SIDE_INITIAL

    sc = Scenario.model_validate(yaml.safe_load(LEARN))
    spec = sc.learning.model_copy(update={"scales": dict.fromkeys(SIDE.names, 0.2),
                                          "warm_start": "first_simulator"})
    robot = MANAGER.robot("fullsize")()

    def state(engine, warm_from=None):
        ep = EpisodeSpec(engine, ControllerSpec(name="directional"), 375.0, 90.0, 0.001)
        return JobState(sc, spec, SIDE, Job(engine, 375.0, 90.0), tmp_path / f"{engine}.jsonl",
                        episode_config(sc, ep, MANAGER, robot), MANAGER, warm_from)

    source = state("mujoco")
    dependent = state("pybullet", warm_from=source)
    assert dependent.first_learned == 2
    six = {"step_x_m": 0.3, "step_y_m": 0.0, "left_shoulder_pitch_deg": 0.0,
           "left_shoulder_roll_deg": 20.0, "right_shoulder_pitch_deg": 0.0,
           "right_shoulder_roll_deg": 20.0}
    trial0 = {"cost": 1000.0, "parts": {}, "metrics": {},
              "info": {"key": [0.2, 0.0], "landing": "forward", "params": six}}
    source.record(trial0)
    assert source.done and source.unused.startswith("does not use side_hip_flexion_rad")
    assert source.result().unused == source.unused
    side0 = {**trial0, "info": {"key": [0.0, -0.2], "landing": "side",
                                "params": dict(SIDE_INITIAL)}}
    dependent.record(side0)
    assert dependent.unused is None and dependent.ready
    _, _, _, params = dependent.next_task()  # cold: the learner's first proposal
    assert dependent.first_learned == 1 and dependent.warm_from is None
    assert set(params) == set(SIDE.names) and params != SIDE_INITIAL
    for s in (source, dependent):
        s.close()


def test_the_backward_landing_tucks_the_chin_where_the_robot_has_a_neck():
    """The NAO's HeadPitch (robot.yaml `head_pitch` sign): the backward landing's target
    flexes the neck by back_neck_flexion_rad; the full-size robot has no neck joint."""
    nao = MANAGER.robot("nao")()
    assert nao.sign_key("head", "pitch") == "head_pitch"
    assert nao.sign("head", "pitch") == 1
    from fallbench_controllers.directional import BACK_INITIAL

    directional = MANAGER.controller("directional")(nao, dict(BACK_INITIAL))
    q = directional._backward_targets()
    neck = nao.joint_names.index(nao.joint("head", "pitch"))
    assert q[neck] == pytest.approx(directional.params.back_neck_flexion_rad)
    fullsize = MANAGER.robot("fullsize")()
    assert fullsize.joint("head", "pitch") is None


def test_a_robot_whose_shoulders_cannot_reach_behind_rolls_back_with_its_arms_overhead():
    """`back_arms: overhead` (the NAO's robot.yaml): the backward landing learns its own
    contract (the shoulders between 1.5 and 3.7 rad of flexion, the arms up over the
    head), its targets raise the arms, and the declared landing lets the back touch but
    never the head. The full-size robot keeps the sit-down onto the hands behind."""
    from fallbench_controllers.directional import BACK, BACK_OVERHEAD, BACK_OVERHEAD_INITIAL

    nao = MANAGER.robot("nao")()
    params = DIRECTIONAL.resolved_params(nao, {"learn_landing": "backward"})
    assert params.back_arms == "overhead"
    assert DIRECTIONAL.learnable_for(params) is BACK_OVERHEAD
    shoulder = {p.name: p for p in BACK_OVERHEAD.params}["back_shoulder_flexion_rad"]
    assert (shoulder.lower, shoulder.upper) == (1.5, 3.7)
    assert DIRECTIONAL.store_name(params) == "directional_backward"
    fullsize = MANAGER.robot("fullsize")()
    assert DIRECTIONAL.learnable_for(DIRECTIONAL.resolved_params(
        fullsize, {"learn_landing": "backward"})) is BACK

    directional = DIRECTIONAL(nao, dict(BACK_OVERHEAD_INITIAL))
    q = directional._backward_targets()
    for side in ("left", "right"):
        joint = nao.joint(f"{side}_arm", "shoulder_pitch")
        flexion = nao.sign(f"{side}_arm", "shoulder_pitch") * (
            q[nao.joint_names.index(joint)] - nao.straight_arm(joint))
        assert flexion == pytest.approx(BACK_OVERHEAD_INITIAL["back_shoulder_flexion_rad"])
    directional.landing = "backward"
    intent = directional.intent()
    assert set(intent.forbidden) == {"head"}
    assert set(intent.sequence[0].groups) >= {"pelvis", "trunk"}


NAO_FORWARD = """name: fwd
robot: nao
simulators: [mujoco]
controllers: [directional]
timestep_s: 0.001
settle_s: 0.3
duration_s: 1.5
mcap: false
push: {body: trunk, duration_s: 0.1, magnitudes_N: [35.42], angles_deg: [0]}
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  trials: 2
  start: store
  cost: {intent_penalty: true}
"""


def test_every_trial_runs_with_the_fixed_settings_of_the_store_trial_0_read(tmp_path: Path):
    """The NAO's directional forward landing starts from its tripod store, whose fixed
    settings (the NAO's tripod section: a 35 deg trunk bend) are not the directional
    controller's defaults (55 deg). Every trial runs with the store's settings, and the
    learned store records them: before, trials 1 and on ran the defaults while the store
    said 35 deg, so a run of the learned store was not the motion that was learned."""
    from fallbench.cli import main

    scenario = tmp_path / "fwd.yaml"
    scenario.write_text(NAO_FORWARD)
    out = tmp_path / "out"
    assert main(["learn", str(scenario), "--out", str(out), "--workers", "1",
                 "--no-install"]) == 0
    lines = [json.loads(x) for x in
             (out / "learn_cma" / "mujoco__35.42N_0deg.jsonl").read_text().splitlines()]
    trials = [x for x in lines if "trial" in x]
    assert len(trials) == 3
    assert [x["info"]["fixed_params"]["trunk_pitch_deg"] for x in trials] == [35.0] * 3
    store = json.loads((out / "learn_cma" / "directional-nao-mujoco.json").read_text())
    assert store["controller_params"]["trunk_pitch_deg"] == 35.0


def test_learning_searches_the_angles_only_where_the_robots_joints_reach():
    """`fallbench learn` narrows each sideways and backward angle's bounds to what the
    robot's joints reach (URDF limits, by function): the full-size robot's shoulders
    extend 1.2 rad (the declared bound: 2.5), the Talos's not at all, so its overhead
    roll searches up to its 2.88 rad of flexion (declared: 3.7)."""
    def bounds(robot_name, landing, name):
        robot = MANAGER.robot(robot_name)()
        contract = DIRECTIONAL.learning_contract(
            robot, DIRECTIONAL.resolved_params(robot, {"learn_landing": landing}))
        (p,) = [p for p in contract.params if p.name == name]
        return p.lower, p.upper

    assert bounds("fullsize", "backward", "back_shoulder_flexion_rad") == pytest.approx(
        (-1.2, 0.5), abs=0.01)
    assert bounds("talos", "backward", "back_shoulder_flexion_rad") == pytest.approx(
        (1.5, 2.88), abs=0.01)
    assert bounds("nao", "side", "side_hip_flexion_rad")[1] < 2.0  # its hips: 88 deg


def test_the_forward_landing_can_step_with_the_foot_on_the_falls_side():
    """forward_step: fall_side: a forward fall toward the robot's left steps with the
    left foot (recorded as the swing foot), one toward its right and one nearly straight
    ahead with swing_foot; the default steps with swing_foot whatever the side (MuJoCo,
    the full-size robot, initial values)."""
    scenario = Scenario.model_validate(dict(
        name="fs", robot="fullsize", simulators=["mujoco"], timestep_s=0.001,
        settle_s=0.3, duration_s=1.0, mcap=False,
        controllers=["directional", {"name": "directional", "label": "fs", "params": {
            "forward_step": "fall_side", "parameters": "initial"}}],
        push=dict(duration_s=0.1, magnitudes_N=[300.0], angles_deg=[0, 30, 330])))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    rows = {(s.controller.display, s.angle_deg): runner.run(s, link_poses=False).row
            for s in scenario.episodes()}
    for angle in (0.0, 30.0, 330.0):
        assert json.loads(rows["directional", angle]["controller_info"])["landing"] == "forward"
        assert rows["directional", angle]["swing_foot"] == "r_foot"
    direction = {a: json.loads(rows["fs", a]["controller_info"])["fall_direction_deg"]
                 for a in (0.0, 30.0, 330.0)}
    assert abs(direction[0.0]) < 10.0 < direction[30.0] and direction[330.0] < -10.0
    assert [rows["fs", a]["swing_foot"] for a in (0.0, 30.0, 330.0)] == [
        "r_foot", "r_foot", "l_foot"]
