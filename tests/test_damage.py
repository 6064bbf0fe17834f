"""Damage beyond the impact forces: protected parts from robot.yaml, their hits in a real
episode, the damage score with the scenario's weights, and the directions a controller
is built for (``not_applicable`` elsewhere, never a failure)."""

from __future__ import annotations

import pytest
import yaml

from fallbench.config.scenario import Scenario
from fallbench.core.intent import FORWARD_FALLS_DEG, LandingIntent, check_landing
from fallbench.core.plugins import PluginManager
from fallbench.core.robot import DEFAULT_HIT_FRACTION_OF_WEIGHT, Robot
from fallbench.errors import InputError
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()

def _robot_copy(tmp_path, **changes) -> Robot:
    src = MANAGER.robot("fullsize")()
    meta = yaml.safe_load(src.source.read_text())
    meta["urdf"] = str(src.urdf_path)
    meta.update(changes)
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(meta))
    return Robot.from_yaml(tmp_path / "robot.yaml")

def test_protected_parts_default_to_the_head_at_a_share_of_the_weight(tmp_path):
    robot = _robot_copy(tmp_path)
    links, hit_N = robot.protected_parts["head"]
    assert "head" in links and set(robot.protected_parts) == {"head"}
    assert hit_N == pytest.approx(DEFAULT_HIT_FRACTION_OF_WEIGHT * 55.0 * 9.81)

def test_protected_parts_name_roles_or_links_and_a_misspelt_one_is_one_line(tmp_path):
    robot = _robot_copy(tmp_path, protected_parts={"head": {"hit_force_N": 10.0},
                                                   "l_upper_arm": {}})
    assert robot.protected_parts["head"][1] == 10.0
    assert robot.protected_parts["l_upper_arm"][0] == ("l_upper_arm",)
    with pytest.raises(InputError) as exc:
        _robot_copy(tmp_path, protected_parts={"haed": {}})
    (line,) = exc.value.lines
    assert "protected_parts.haed" in line and "did you mean 'head'" in line

def _run(controllers, angles_deg, **extra):
    scenario = Scenario.model_validate(dict(
        name="damage", robot="fullsize", simulators=["mujoco"], controllers=controllers,
        timestep_s=0.001, settle_s=0.3, duration_s=2.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[300.0], angles_deg=angles_deg), **extra))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    return {(s.controller.display, s.angle_deg): runner.run(s).row
            for s in scenario.episodes()}

@pytest.fixture(scope="module")
def rows():
    return _run(["knee", "tripod"], [0.0, 180.0])

def test_a_backward_knee_fall_hits_the_head_and_the_tripod_does_not(rows):
    back, forward = rows["knee", 180.0], rows["tripod", 0.0]
    assert back["protected_part_hits"] == 1 and back["protected_parts_hit"] == "head"
    head_N = float(back["protected_part_forces"].split("head:")[1])
    assert head_N > MANAGER.robot("fullsize")().protected_parts["head"][1]
    assert back["protected_part_peak_N"] == pytest.approx(head_N, abs=0.06)
    assert forward["protected_part_hits"] == 0 and forward["protected_parts_hit"] == ""

def test_the_damage_score_is_its_weighted_terms(rows):
    for row in rows.values():
        terms = dict(t.split(":") for t in row["damage_terms"].split(";"))
        assert row["damage_score"] == pytest.approx(sum(float(v) for v in terms.values()),
                                                    abs=5e-3)
        weight_N = 55.0 * 9.81
        assert float(terms["peak_force"]) == pytest.approx(
            row["peak_force_10ms_N"] / weight_N, abs=1e-3)
        assert float(terms["protected_hits"]) == 5.0 * row["protected_part_hits"]
    # The robot that stops high in a tripod takes less damage than the one on its head.
    assert rows["tripod", 0.0]["damage_score"] < 0.5 * rows["knee", 180.0]["damage_score"]

def test_the_scenario_sets_the_weights():
    heavy = _run(["knee"], [180.0], damage={"protected_hit_weight": 100.0,
                                            "peak_force_weight": 0.0})["knee", 180.0]
    terms = dict(t.split(":") for t in heavy["damage_terms"].split(";"))
    assert float(terms["protected_hits"]) == 100.0 and float(terms["peak_force"]) == 0.0

def test_controllers_built_for_forward_falls_are_not_applicable_elsewhere(rows):
    assert rows["tripod", 0.0]["landing_as_intended"] == "yes"
    for label in ("knee", "tripod"):
        row = rows[label, 180.0]
        assert row["landing_as_intended"] == "not_applicable"
        assert "built for pushes at -45 to 45 deg" in row["landing_detail"]

def test_push_directions_wrap_around_the_clock():
    intent = LandingIntent("x", push_angles_deg=FORWARD_FALLS_DEG)
    assert intent.applies_to(0) and intent.applies_to(330) and intent.applies_to(-30)
    assert not intent.applies_to(90) and not intent.applies_to(180)
    assert check_landing(intent, {}, 60.0)[0] == "not_applicable"
    assert check_landing(LandingIntent("any"), {}, 180.0)[0] == "yes"
    assert LandingIntent("back", push_angles_deg=(135, 225)).applies_to(-170)


def test_the_directions_report_marks_what_a_controller_is_not_built_for(tmp_path):
    import csv

    from fallbench.cli import main

    scenario = dict(
        name="dirs", robot="fullsize", simulators=["mujoco"], controllers=["none", "tripod"],
        timestep_s=0.001, settle_s=0.3, duration_s=2.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[300.0], angles_deg=[0, 90, 180, 270]))
    (tmp_path / "dirs.yaml").write_text(yaml.safe_dump(scenario))
    folder = tmp_path / "out"
    assert main(["run", str(tmp_path / "dirs.yaml"), "--out", str(folder),
                 "--workers", "1"]) == 0
    text = (folder / "compare" / "directions.md").read_text()
    (tripod_row,) = [line for line in text.splitlines()
                     if line.startswith("| tripod |")][:1]
    tripod_cells = [c.strip() for c in tripod_row.strip("|").split("|")]
    assert tripod_cells[2:5] == ["n/a", "n/a", "n/a"] and float(tripod_cells[1]) < 1.0
    rows = list(csv.DictReader(open(folder / "compare" / "directions.csv")))
    assert {(r["angle_deg"], r["applicable"]) for r in rows} == {
        ("0.0", "True"), ("90.0", "False"), ("180.0", "False"), ("270.0", "False")}
    assert (folder / "plots" / "directions_mujoco.png").stat().st_size > 10_000
    # The strategies table averages the tripod over the one push it is built for (0 deg),
    # not over the three it is not: its mean is its 0 deg ratio.
    strategies = (folder / "compare" / "strategies.md").read_text()
    (row,) = [line for line in strategies.splitlines() if line.startswith("| mujoco | tripod |")]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2] == "1" and float(cells[3]) == pytest.approx(float(tripod_cells[1]), abs=0.01)
    assert cells[5].endswith("/1 (3 not applicable)")


def test_the_directional_controller_lands_by_the_fall_direction():
    """Forward a tripod, sideways on the falling side's hand, backward on both hands
    behind; the head never touches, and each lands well under `none` (MuJoCo, 375 N)."""
    import json

    from fallbench_controllers.directional import fall_direction_deg

    assert fall_direction_deg([1.0, -1.0], [0.0, 0.0]) == pytest.approx(45.0)
    assert fall_direction_deg([-1.0, 0.0], [0.0, 0.0]) == pytest.approx(-180.0)
    scenario = Scenario.model_validate(dict(
        name="dir", robot="fullsize", simulators=["mujoco"],
        controllers=["none", "directional"], timestep_s=0.001, settle_s=0.3,
        duration_s=2.5, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[375.0], angles_deg=[0, 90, 180])))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    rows = {(s.controller.display, s.angle_deg): runner.run(s).row
            for s in scenario.episodes()}
    for angle, landing in ((0.0, "forward"), (90.0, "side"), (180.0, "backward")):
        row, base = rows["directional", angle], rows["none", angle]
        assert json.loads(row["controller_info"])["landing"] == landing
        assert row["landing_as_intended"] == "yes", row["landing_detail"]
        assert row["protected_part_hits"] == 0
        assert row["peak_force_10ms_N"] < 0.6 * base["peak_force_10ms_N"]
    back = rows["directional", 180.0]["contact_order"].split(";")
    assert {"l_hand", "r_hand"} <= set(back) and "head" not in back
