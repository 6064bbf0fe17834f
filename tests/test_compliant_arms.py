"""The tripod with compliant arms (``params: {arms: compliant}``): a joint impedance from
the first hand touchdown, its stiffness and damping learned next to the six, stores of
their own, and lower hand forces than the stiff arms on a real episode."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()
TRIPOD = MANAGER.controller("tripod")


def test_compliant_arms_learn_eight_parameters_into_their_own_stores():
    robot = MANAGER.robot("fullsize")()
    stiff = TRIPOD.resolved_params(robot, {})
    compliant = TRIPOD.resolved_params(robot, {"arms": "compliant"})
    assert len(TRIPOD.learnable_for(stiff).names) == 6
    names = TRIPOD.learnable_for(compliant).names
    assert names[:6] == TRIPOD.learnable_for(stiff).names
    assert names[6:] == ("arm_stiffness_scale", "arm_damping_scale")
    assert TRIPOD.store_name(compliant) == "tripod_compliant"
    # Without a compliant store the robot's stiff store gives the six (the arms initial).
    path = TRIPOD.store_file(robot, compliant, "mujoco")
    expected = "tripod_compliant-fullsize-mujoco.json"
    assert path.name == (expected if (path.parent / expected).is_file()
                         else "tripod-fullsize-mujoco.json")


def _rows(labels_params: dict, push_N: float = 300.0) -> dict:
    scenario = Scenario.model_validate(dict(
        name="arms", robot="fullsize", simulators=["mujoco"],
        controllers=[{"name": "tripod", "label": k, "params": v}
                     for k, v in labels_params.items()],
        timestep_s=0.001, settle_s=0.3, duration_s=2.5, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[push_N], angles_deg=[0])))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    return {s.controller.display: runner.run(s) for s in scenario.episodes()}


def test_compliant_arms_yield_at_contact_and_lower_the_hand_force():
    res = _rows({"stiff": {}, "compliant": {"arms": "compliant"}})  # the robot's stores
    stiff, compliant = res["stiff"], res["compliant"]
    info = json.loads(compliant.row["controller_info"])
    assert info["arms_compliant_s"] < info["arms_hold_s"] == pytest.approx(
        info["arms_compliant_s"] + 0.08, abs=1.5e-3)
    assert "arms_compliant_s" not in json.loads(stiff.row["controller_info"])
    assert compliant.row["params_source"].startswith("store:tripod")
    # The measured effect (MuJoCo, 300 N): the bent, yielding elbows take the hand impact
    # over a longer time; the robot still stops high on its feet and hands.
    assert compliant.row["peak_hand_force_10ms_N"] < 0.85 * stiff.row["peak_hand_force_10ms_N"]
    assert compliant.row["landing_as_intended"] == "yes"
    assert compliant.row["final_com_height_m"] > 0.5 * compliant.row["initial_com_height_m"]


LEARN = """
name: c
robot: fullsize
simulators: [mujoco]
controllers: [{{name: tripod, params: {{arms: compliant}}}}]
timestep_s: 0.002
settle_s: 0.2
duration_s: 1.6
push: {{body: trunk, duration_s: 0.1, magnitudes_N: [300], angles_deg: [0]}}
learning: {{learner: cma, {learning}, controller_params: {{arms: compliant}}}}
"""


def _learn(tmp_path: Path, learning: str) -> Path:
    """``fallbench learn`` of the compliant arms on one MuJoCo push; its results folder."""
    from fallbench.cli import main

    scenario = tmp_path / "c.yaml"
    scenario.write_text(LEARN.format(learning=learning))
    out = tmp_path / "out"
    assert main(["learn", str(scenario), "--out", str(out), "--workers", "1",
                 "--no-install"]) == 0
    return out


def test_fallbench_learn_learns_the_compliant_arms(tmp_path: Path):
    out = _learn(tmp_path, "trials: 3")
    store = json.loads((out / "learn_cma" / "tripod_compliant-fullsize-mujoco.json").read_text())
    assert store["params"][6:] == ["arm_stiffness_scale", "arm_damping_scale"]
    (entry,) = store["entries"]
    assert 0.02 <= entry["params"]["arm_stiffness_scale"] <= 2.0
    assert store["controller_params"]["arms"] == "compliant"


def test_learning_can_start_from_the_robots_store(tmp_path: Path):
    """``learning.start: store``: trial 0 runs what the robot's store gives (for the
    compliant arms without a store of their own: the stiff tripod's six, the arms'
    initial gains), and the learner searches around it."""
    out = _learn(tmp_path, "trials: 2, start: store")
    lines = [json.loads(x) for x in
             (out / "learn_cma" / "mujoco__300N_0deg.jsonl").read_text().splitlines()]
    trial0 = next(x for x in lines if x.get("trial") == 0)
    assert trial0["metrics"]["params_source"].startswith("store:tripod")
    robot = MANAGER.robot("fullsize")()
    params = TRIPOD.resolved_params(robot, {"arms": "compliant", "parameters": "learned"})
    from fallbench.core.store import ParameterStore

    store = ParameterStore.load(TRIPOD.store_file(robot, params, "mujoco"))
    if store.controller_params.get("arms") != "compliant":  # the stiff store served it
        assert trial0["params"]["arm_stiffness_scale"] == 0.3
    looked_up = store.lookup(trial0["info"]["key"]).params
    assert trial0["params"]["left_shoulder_pitch_deg"] == pytest.approx(
        looked_up["left_shoulder_pitch_deg"])
