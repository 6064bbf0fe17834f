"""The wrong verdicts of the first milestone's reports, each pinned right.

- a controller is checked against its own declared intent, whatever its label;
- the tripod landing on its elbows or forearms is not as intended;
- a tripod that ran its initial values is never listed as learned in Table I, nor one
  whose store was learned on another engine;
- a report needs the robot's plugin: without it, one line and exit 2;
- the push of interest and the CoM thresholds come from the scenario and the robot.
"""

from __future__ import annotations

from pathlib import Path

import folders
import pytest

from fallbench.cli import main
from fallbench.config.scenario import Scenario
from fallbench.core.intent import check_landing
from fallbench.core.plugins import PluginManager

SCENARIO = {
    "name": "verdicts", "robot": "fullsize", "simulators": ["mujoco"],
    "controllers": ["none", {"name": "tripod", "params": {"parameters": "initial"}}],
    "timestep_s": 0.001, "settle_s": 0.5, "duration_s": 3.0,
    "push": {"duration_s": 0.1, "magnitudes_N": [260, 280], "angles_deg": [0]},
}


def tripod_intent():
    pytest.importorskip("placo")
    pm = PluginManager()
    return pm.controller("tripod")(pm.robot("fullsize")()).intent()


def test_the_tripod_landing_on_its_forearms_is_not_as_intended():
    intent = tripod_intent()
    good = {"r_foot": 1.0, "l_hand": 1.2, "r_hand": 1.25}
    assert check_landing(intent, good) == ("yes", "")
    for link in ("l_forearm", "r_upper_arm"):
        verdict, detail = check_landing(intent, {**good, link: 1.21})
        assert verdict == "no" and "forbidden contact" in detail and link in detail
    verdict, detail = check_landing(intent, {**good, "l_shank": 1.3})  # a knee
    assert verdict == "no" and "left_knee" in detail
    verdict, detail = check_landing(intent, {"r_foot": 1.0, "l_hand": 1.2})  # one hand
    assert verdict == "no" and "right_hand" in detail
    verdict, detail = check_landing(intent, {"l_hand": 0.9, "r_foot": 1.0, "r_hand": 1.1})
    assert verdict == "no" and "before" in detail  # a hand before the swing foot
    verdict, detail = check_landing(intent, {**good, "l_thigh": 1.1})
    assert verdict == "no" and "l_thigh" in detail  # a thigh before the hands


def test_a_controller_without_intent_is_unchecked():
    assert check_landing(None, {"head": 1.0})[0] == "unchecked"


def test_a_labelled_copy_of_knee_gets_the_verdict_of_knee():
    pytest.importorskip("mujoco")
    from fallbench.run.runner import EpisodeRunner

    sc = Scenario.model_validate({**SCENARIO, "duration_s": 1.5, "mcap": False, "controllers": [
        "knee", {"name": "knee", "label": "my_knee"}],
        "push": {"duration_s": 0.1, "magnitudes_N": [280], "angles_deg": [0]}})
    runner = EpisodeRunner(sc)
    verdicts = {r.row["controller"]: r.row["landing_as_intended"]
                for r in map(runner.run, sc.episodes())}
    assert verdicts["knee"] in ("yes", "no")
    assert verdicts["my_knee"] == verdicts["knee"]


# Reports over a results folder written here ----------------------------------------
def write_folder(root: Path, rows: list[dict], scenario: dict = SCENARIO) -> Path:
    return folders.write_folder(root, rows, scenario)


def row(controller: str, push_N: float, peak: float, source: str = "initial", **extra):
    return folders.row(controller, push_N, peak, params_source=source,
                       max_kinetic_energy_J=peak / 40, **extra)


def test_initial_values_are_never_listed_as_learned(tmp_path):
    pytest.importorskip("placo")
    rows = [row("none", 260, 12000), row("none", 280, 12000),
            row("tripod", 260, 4000), row("tripod", 280, 4000)]  # labelled tripod, initial
    folder = write_folder(tmp_path / "initial", rows)
    assert main(["compare", str(folder)]) == 0
    assert not list(folder.glob("table1_*"))  # nothing learned here: no Table I
    other = "store:tripod-fullsize-dart.json#280N_0deg@dart/fullsize"  # another engine's
    rows[3] = row("tripod", 280, 4000, source=other)
    folder = write_folder(tmp_path / "transfer", rows)
    assert main(["compare", str(folder)]) == 0
    assert not list(folder.glob("table1_*"))
    assert (folder / "transfer.md").is_file()  # it is a transfer, and is reported as one


def test_table1_holds_only_values_learned_for_this_robot_on_this_engine(tmp_path):
    pytest.importorskip("placo")
    here = "store:tripod-fullsize-mujoco.json#{}@mujoco/fullsize"
    rows = [row("none", 260, 12000), row("none", 280, 12000),
            row("tripod_initial", 260, 5000), row("tripod_initial", 280, 5000),
            row("tripod", 260, 3000, here.format("260N_0deg")),
            row("tripod", 280, 3600, here.format("280N_0deg"))]
    scenario = {**SCENARIO, "report": {"focus_push_N": 260}}
    folder = write_folder(tmp_path / "t1", rows, scenario)
    assert main(["compare", str(folder)]) == 0
    table = (folder / "table1_mujoco.md").read_text()
    assert "| 260 | 0 | 12000 | 5000 | 3000 | 0.42 | 0.25 |" in table
    assert "- real tripods: 2 of 2" in table
    assert "peak KE at 260 N, 0 deg: none 300 J, initial 125 J, learned 75 J" in table


def test_real_tripods_are_relative_to_the_robot(tmp_path):
    pytest.importorskip("placo")
    here = "store:tripod-fullsize-mujoco.json#280N_0deg@mujoco/fullsize"
    rows = [row("none", 280, 12000), row("tripod", 280, 3000, here,
                                         final_com_height_m=0.34)]  # under half of 0.70
    folder = write_folder(tmp_path / "low", rows)
    assert main(["compare", str(folder)]) == 0
    assert "- real tripods: 0 of 1" in (folder / "table1_mujoco.md").read_text()
    scenario = {**SCENARIO, "report": {"min_final_com_fraction": 0.45}}
    folder = write_folder(tmp_path / "lower", rows, scenario)
    assert main(["compare", str(folder)]) == 0
    assert "- real tripods: 1 of 1" in (folder / "table1_mujoco.md").read_text()


def test_compare_without_the_robot_plugin_is_one_line(tmp_path, capsys):
    rows = [row("none", 280, 12000), row("tripod", 280, 3000)]
    folder = write_folder(tmp_path / "g1", rows, {**SCENARIO, "robot": "unitree_g1_missing"})
    assert main(["compare", str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "run.json: scenario.robot" in err[0] and "unitree_g1_missing" in err[0]
