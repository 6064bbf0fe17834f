"""``learning.end_at_rest``: a learning trial ends once the robot is at rest after the
landing, and costs what the whole episode costs."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from fallbench.cli import main
from fallbench.config.learning import LearningSpec, RestSpec
from fallbench.config.scenario import ControllerSpec, EpisodeSpec, Scenario
from fallbench.core.plugins import PluginManager
from fallbench.learn.cost import trial_cost
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()
ENGINES = [e for e in ("mujoco", "pybullet", "dart")
           if MANAGER.registry("simulator").get(e).available]
COST = LearningSpec.model_validate({"cost": {"com_threshold_m": 0.35,
                                             "ke_weight_N_per_J": 30.0}}).cost


@pytest.mark.parametrize("engine", ENGINES)
def test_a_trial_that_comes_to_rest_ends_there_and_costs_the_same(engine):
    sc = Scenario.model_validate(dict(
        name="rest", robot="fullsize", simulators=[engine], controllers=["tripod"],
        timestep_s=0.001, settle_s=0.5, duration_s=3.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[240], angles_deg=[0])))
    runner = EpisodeRunner(sc, MANAGER)
    ep = EpisodeSpec(engine, ControllerSpec(name="tripod", params={"parameters": "initial"}),
                     240.0, 0.0, 0.001)
    whole = runner.run(ep, link_poses=False)
    short = runner.run(ep, link_poses=False, end_at_rest=RestSpec())
    ended = short.record.meta["ended_at_rest_s"]
    assert whole.record.meta["ended_at_rest_s"] is None
    # The initial tripod holds still well before the end (about 2.3-2.6 s on each engine)
    assert ended is not None and ended < 3.2 and short.record.n < whole.record.n
    assert short.record.time_s[-1] == pytest.approx(ended)  # the state the stop read
    c_whole = trial_cost(whole.row, whole.per_link, runner.robot, COST, runner.standing_com_m)
    c_short = trial_cost(short.row, short.per_link, runner.robot, COST, runner.standing_com_m)
    assert c_short[0] == pytest.approx(c_whole[0], rel=1e-9)  # peaks and KE are behind
    final = (float(short.row["final_com_height_m"]), float(whole.row["final_com_height_m"]))
    assert abs(final[0] - final[1]) < 0.005  # at rest: the CoM stays where it is


def test_a_robot_tipping_slowly_over_its_support_is_not_at_rest():
    """MuJoCo, 350 N at 10 deg, the tripod with six values a learned store once blended
    for it: the robot lands a tripod whose kinetic energy stays under the threshold from
    about 2.25 to 2.5 s while it passes slowly over its support's edge, then the trunk
    lands (3.4 s, CoM 0.23 m). The energy alone calls that rest; the CoM's travel not."""
    pytest.importorskip("mujoco")
    sc = Scenario.model_validate(dict(
        name="rest", robot="fullsize", simulators=["mujoco"], controllers=["tripod"],
        timestep_s=0.001, settle_s=0.5, duration_s=3.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[350], angles_deg=[10])))
    runner = EpisodeRunner(sc, MANAGER)
    six = {"step_x_m": 0.2453091985718956, "step_y_m": 0.039519950338888644,
           "left_shoulder_pitch_deg": 27.736685029650133,
           "left_shoulder_roll_deg": 21.64070457965136,
           "right_shoulder_pitch_deg": -6.479557305389802,
           "right_shoulder_roll_deg": 7.607902965103694}
    ep = EpisodeSpec("mujoco", ControllerSpec(name="tripod", params=six), 350.0, 10.0, 0.001)
    whole = runner.run(ep, link_poses=False)
    assert float(whole.row["final_com_height_m"]) < 0.3  # it ends on its trunk
    energy_only = runner.run(ep, link_poses=False, end_at_rest=RestSpec(com_travel_m=1.0))
    assert energy_only.record.meta["ended_at_rest_s"] is not None  # fooled: stopped early
    assert float(energy_only.row["final_com_height_m"]) > 0.35
    rest = runner.run(ep, link_poses=False, end_at_rest=RestSpec())
    assert rest.record.meta["ended_at_rest_s"] is None  # the default sees it move on
    assert float(rest.row["final_com_height_m"]) == pytest.approx(
        float(whole.row["final_com_height_m"]))


def test_a_robot_that_never_rests_runs_the_whole_episode():
    sc = Scenario.model_validate(dict(
        name="rest", robot="fullsize", simulators=["mujoco"], controllers=["none"],
        timestep_s=0.001, settle_s=0.5, duration_s=1.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0])))
    runner = EpisodeRunner(sc, MANAGER)
    ep = sc.episodes()[0]
    result = runner.run(ep, link_poses=False, end_at_rest=RestSpec())
    assert result.record.meta["ended_at_rest_s"] is None  # still falling at 1.0 s
    assert result.record.n == runner.run(ep, link_poses=False).record.n


def test_end_at_rest_with_the_effort_limit_term_is_one_line(tmp_path: Path, capsys):
    data = dict(
        name="rest", robot="fullsize", simulators=["mujoco"], controllers=["tripod"],
        timestep_s=0.001, settle_s=0.2, duration_s=1.0,
        push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0]),
        learning=dict(controller="tripod", end_at_rest={},
                      cost=dict(effort_limit_weight_N_per_s=2000.0)))
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["validate", str(path)]) == 2
    err = [x for x in capsys.readouterr().err.strip().splitlines()
           if not x.startswith("warning:")]
    assert len(err) == 1 and err[0].startswith(f"{path}: learning: "), err
    assert "end_at_rest" in err[0] and "effort_limit_weight_N_per_s" in err[0]
