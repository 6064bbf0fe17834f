"""A third-party plugin (tests/plugins/fb_testplugin.py) used as a researcher would:
its learnable controller is learned by `fallbench learn`, its metric lands in
summary.csv and the cross-engine comparison, and its report is written by both `run`
and `compare`. Its controller declares no landing intent, so it is `unchecked`."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import pytest
import yaml

from fallbench.cli import main
from fallbench.core.plugins import ENV_VAR, PluginManager, reset_plugin_manager

pytest.importorskip("mujoco")
pytest.importorskip("dartpy")

HERE = Path(__file__).resolve().parent


@pytest.fixture
def plugin(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.syspath_prepend(str(HERE / "plugins"))
    sys.modules.pop("fb_testplugin", None)
    import fb_testplugin

    reset_plugin_manager(PluginManager(plugins=[fb_testplugin]))
    yield fb_testplugin
    reset_plugin_manager()
    sys.modules.pop("fb_testplugin", None)


def scenario(tmp_path: Path, **extra) -> Path:
    data = {
        "name": "third_party", "robot": "fullsize", "simulators": ["mujoco", "dart"],
        "controllers": ["none", "test_squat"], "timestep_s": 0.001, "settle_s": 0.3,
        "duration_s": 1.2, "mcap": False,
        "push": {"duration_s": 0.1, "magnitudes_N": [300], "angles_deg": [0]},
        **extra,
    }
    path = tmp_path / "third_party.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def rows(folder: Path) -> list[dict]:
    with (folder / "summary.csv").open(newline="") as f:
        return list(csv.DictReader(f))


def test_metric_report_and_unchecked_controller(plugin, tmp_path):
    out = tmp_path / "out"
    assert main(["run", str(scenario(tmp_path)), "--out", str(out), "--workers", "1"]) == 0
    summary = rows(out)
    assert {r["simulator"] for r in summary} == {"mujoco", "dart"}
    for r in summary:
        assert 0.0 <= float(r["max_trunk_tilt_deg"]) <= 180.0
        assert r["landing_as_intended"] == "unchecked"  # declares nothing: never "ok"
    squat = [r for r in summary if r["controller"] == "test_squat"]
    assert all(r["params_source"] == "initial" for r in squat)
    assert (out / "test_episode_count.md").read_text() == (
        "mujoco: 2 episodes\ndart: 2 episodes\n")
    engines = (out / "compare" / "engines.md").read_text()
    assert "max trunk tilt (deg)" in engines
    strategies = (out / "compare" / "strategies.md").read_text()
    assert "| test_squat |" in strategies and "unchecked" in strategies
    (out / "test_episode_count.md").unlink()
    assert main(["compare", str(out)]) == 0  # compare runs the same reports
    assert (out / "test_episode_count.md").is_file()


def test_fallbench_learn_learns_a_third_party_controller(plugin, tmp_path):
    learning = {"controller": "test_squat", "learner": "cma", "trials": 3,
                "learner_params": {"popsize": 3}}
    path = scenario(tmp_path, simulators=["mujoco"], learning=learning)
    out = tmp_path / "out"
    assert main(["validate", str(path)]) == 0
    assert main(["learn", str(path), "--out", str(out), "--workers", "1",
                 "--no-install"]) == 0
    folder = out / "learn_cma"
    store = json.loads((folder / "test_squat-fullsize-mujoco.json").read_text())
    assert store["controller"] == "test_squat"
    assert store["key"]["fields"] == ["trunk_vx_mps", "trunk_vy_mps"]
    (entry,) = store["entries"]
    assert entry["id"] == "300N_0deg" and entry["provenance"]["trials"] == 3
    assert 0.0 <= entry["params"]["knee_rad"] <= 2.4  # within the declared bounds
    assert (folder / "learning.md").is_file()
    # The learned values are looked up from that store at run time.
    path = scenario(tmp_path, simulators=["mujoco"], controllers=[
        "none", {"name": "test_squat", "params": {"store": str(folder /
                                                    "test_squat-fullsize-mujoco.json")}}])
    assert main(["run", str(path), "--out", str(tmp_path / "run"), "--workers", "1"]) == 0
    squat = next(r for r in rows(tmp_path / "run") if r["controller"] == "test_squat")
    assert squat["params_source"] == (
        "store:test_squat-fullsize-mujoco.json#300N_0deg@mujoco/fullsize")
    info = json.loads(squat["controller_info"])
    assert info["params"] == pytest.approx(entry["params"])


def test_validate_refuses_learning_a_controller_without_a_contract(plugin, tmp_path, capsys):
    path = scenario(tmp_path, learning={"controller": "none"})
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "learning.controller" in err[0] and "declares no learnable parameters" in err[0]
