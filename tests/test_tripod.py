"""The tripod fall and the knee fall on every available engine, against no control."""

from __future__ import annotations

import numpy as np
import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.report.strategies import tripod_order_ok
from fallbench.run.runner import EpisodeRunner

pytest.importorskip("placo")

MANAGER = PluginManager()
ENGINES = [n for n in ("mujoco", "pybullet", "dart")
           if n in MANAGER.registry("simulator").entries
           and MANAGER.registry("simulator").get(n).available]


def run(engine: str, controllers: list, push_N: float = 280.0, angle_deg: float = 0.0):
    sc = Scenario.model_validate(dict(
        name="t", robot="fullsize", simulators=[engine], controllers=controllers,
        timestep_s=0.001, settle_s=0.5, duration_s=2.5,
        push=dict(duration_s=0.1, magnitudes_N=[push_N], angles_deg=[angle_deg])))
    runner = EpisodeRunner(sc)
    return {spec.controller.display: runner.run(spec).row for spec in sc.episodes()}


@pytest.mark.parametrize("engine", ENGINES)
def test_tripod_lands_on_foot_then_hands_and_halves_the_impact(engine):
    rows = run(engine, ["none", "tripod"])
    none, tripod = rows["none"], rows["tripod"]
    assert tripod["status"] == "ok"
    assert tripod_order_ok(tripod["contact_order"]), tripod["contact_order"]
    assert tripod["peak_force_10ms_N"] <= 0.75 * none["peak_force_10ms_N"]
    assert tripod["max_kinetic_energy_J"] <= 0.7 * none["max_kinetic_energy_J"]
    assert tripod["final_com_height_m"] > none["final_com_height_m"]


@pytest.mark.parametrize("engine", ENGINES)
def test_knee_fall_lands_on_the_knees_first(engine, robot):
    row = run(engine, ["knee"])["knee"]
    assert row["first_contact_body"] in (robot.link("left_knee"), robot.link("right_knee"))


def test_order_check_rejects_a_torso_landing():
    assert tripod_order_ok("l_foot;r_foot;l_hand;r_hand")
    assert not tripod_order_ok("r_foot;torso;l_hand;r_hand")
    assert not tripod_order_ok("l_hand;r_foot;r_hand")
    assert not tripod_order_ok("l_foot;l_hand;r_hand")


def test_tripod_records_gfpe_step_and_clips_an_unreachable_step():
    import json

    rows = run("mujoco", [{"name": "tripod", "label": "far",
                           "params": {"step_x_m": 2.0, "step_y_m": -0.1}}])
    info = json.loads(rows["far"]["controller_info"])
    assert info["step_clipped"] is True
    reach = np.hypot(info["step_x_m"] - 0.0, info["step_y_m"] - 0.085)
    assert reach == pytest.approx(0.55, abs=1e-6)  # clipped to the leg's reach
    assert info["gfpe_x_m"] > 0.05  # a forward push puts the GFPE ahead


def test_initial_step_is_the_midpoint_of_right_foot_and_gfpe():
    import json

    initial = {"name": "tripod", "params": {"parameters": "initial"}}
    info = json.loads(run("mujoco", [initial])["tripod"]["controller_info"])
    assert info["parameter_source"] == "initial"
    assert info["step_clipped"] is False
    assert info["step_x_m"] == pytest.approx(0.5 * (0.0 + info["gfpe_x_m"]), abs=1e-9)
    assert info["step_y_m"] == pytest.approx(0.5 * (-0.085 + info["gfpe_y_m"]), abs=1e-9)


def test_contact_checks_use_the_robots_own_link_names(monkeypatch):
    """A third-party robot names its links as it likes; its roles say which is which."""
    import fallbench.core.plugins as plugins
    from fallbench.report.strategies import robot_links
    from fallbench.report.table1 import is_tripod

    names = {"trunk": "Chest", "pelvis": "Hips", "head": "Skull", "left_foot": "LFoot",
             "right_foot": "RFoot", "left_hand": "LHand", "right_hand": "RHand",
             "left_knee": "LShin", "right_knee": "RShin"}

    class Renamed:
        def link(self, role):
            return names[role]

    class Manager:
        def robot(self, name):
            return Renamed

    monkeypatch.setattr(plugins, "get_plugin_manager", Manager)
    robot_links.cache_clear()
    try:
        assert tripod_order_ok("LFoot;RFoot;LHand;RHand", "renamed")
        assert not tripod_order_ok("RFoot;LHand;Skull;RHand", "renamed")
        row = {"robot": "renamed", "contact_order": "RFoot;LHand;RHand;Chest",
               "final_com_height_m": 0.5, "initial_com_height_m": 0.8}
        assert not is_tripod(row)
        assert is_tripod({**row, "contact_order": "RFoot;LHand;RHand"})
    finally:
        robot_links.cache_clear()
