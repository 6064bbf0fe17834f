"""End to end: `fallbench run` writes a trustworthy, resumable, deterministic results folder."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml

pytest.importorskip("mujoco")

from fallbench.cli import main  # noqa: E402
from fallbench.run.mcap_io import read_mcap  # noqa: E402

SCENARIO = {
    "name": "tiny",
    "robot": "fullsize",
    "simulators": ["mujoco"],
    "controllers": ["none", "limp"],
    "timestep_s": 0.001,
    "settle_s": 0.5,
    "duration_s": 2.0,
    "push": {"body": "trunk", "duration_s": 0.1, "magnitudes_N": [300], "angles_deg": [0]},
}


def write_scenario(tmp_path: Path, **overrides) -> Path:
    data = {**SCENARIO, **overrides}
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def summary(path: Path, drop=("wall_s",)) -> list[dict]:
    with (path / "summary.csv").open() as f:
        return [{k: v for k, v in row.items() if k not in drop} for row in csv.DictReader(f)]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("run")
    scenario = write_scenario(tmp)
    assert main(["run", str(scenario), "--out", str(tmp / "out")]) == 0
    return tmp / "out"


def test_summary_has_the_columns_and_rows(run_dir):
    rows = summary(run_dir, drop=())
    assert [r["controller"] for r in rows] == ["none", "limp"]
    for column in ("simulator", "robot", "controller", "push_N", "angle_deg", "peak_force_N",
                   "peak_force_body", "peak_force_10ms_N", "impulse_Ns",
                   "max_impact_velocity_mps", "first_contact_body", "contact_order",
                   "max_kinetic_energy_J", "min_com_height_m", "final_com_height_m",
                   "peak_trunk_accel_mps2", "timestep_s", "status", "wall_s"):
        assert column in rows[0], column
    assert all(r["status"] == "ok" for r in rows)
    assert float(rows[0]["timestep_s"]) == 0.001


def test_run_json_records_versions_settings_scenario_and_commit(run_dir):
    info = json.loads((run_dir / "run.json").read_text())
    assert info["scenario"]["name"] == "tiny"
    assert "mujoco" in info["versions"]
    settings = info["simulators"]["mujoco"]
    assert settings["timestep_s"] == 0.001
    for key in ("friction", "solref", "cone", "integrator", "solver"):
        assert key in settings
    assert "commit" in info["git"]


def test_mcap_reads_back_with_expected_topics(run_dir, robot):
    path = run_dir / "episodes" / "mujoco__none__300N_0deg.mcap"
    content = read_mcap(path)
    assert {"/tf", "/contacts", "/energy", "/com"} <= set(content["topics"])
    assert content["schemas"]["/tf"] == "foxglove.FrameTransforms"
    assert "robot.urdf" in content["attachments"]
    frames = {t["child_frame_id"] for t in content["first"]["/tf"]["transforms"]}
    assert frames == set(robot.link_names)
    assert content["topics"]["/tf"] >= 200  # 2.5 s at 10 ms


def test_single_push_run_writes_plots(run_dir):
    names = {p.name for p in (run_dir / "plots").glob("*.png")}
    assert {"mujoco_300N_0deg_forces.png", "mujoco_300N_0deg_energies.png",
            "mujoco_300N_0deg_pe_ke.png"} <= names


def test_same_scenario_twice_gives_identical_summary(run_dir, tmp_path):
    scenario = write_scenario(tmp_path)
    assert main(["run", str(scenario), "--out", str(tmp_path / "again")]) == 0
    assert summary(tmp_path / "again") == summary(run_dir)


def test_rerun_skips_finished_episodes_and_force_reruns(tmp_path, capsys):
    scenario = write_scenario(tmp_path, controllers=["none"], duration_s=0.5)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    episode = out / "episodes" / "mujoco__none__300N_0deg.json"
    first = episode.stat().st_mtime_ns
    capsys.readouterr()
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    assert "skipping 1 finished" in capsys.readouterr().out
    assert episode.stat().st_mtime_ns == first
    assert main(["run", str(scenario), "--out", str(out), "--force"]) == 0
    assert episode.stat().st_mtime_ns != first


def test_interrupted_sweep_keeps_finished_episodes(tmp_path, monkeypatch):
    """An episode that raises KeyboardInterrupt stops the sweep; what finished is kept."""
    from fallbench.run import runner as runner_mod

    scenario = write_scenario(tmp_path, controllers=["none", "limp"], duration_s=0.5)
    out = tmp_path / "out"
    real_run = runner_mod.EpisodeRunner.run

    def run_then_interrupt(self, spec):
        if spec.controller.name == "limp":
            raise KeyboardInterrupt
        return real_run(self, spec)

    monkeypatch.setattr(runner_mod.EpisodeRunner, "run", run_then_interrupt)
    assert main(["run", str(scenario), "--out", str(out), "--workers", "1"]) == 130
    assert [r["controller"] for r in summary(out)] == ["none"]
    monkeypatch.setattr(runner_mod.EpisodeRunner, "run", real_run)
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    assert [r["controller"] for r in summary(out)] == ["none", "limp"]


def test_show_prints_the_summary(run_dir, capsys):
    assert main(["show", str(run_dir)]) == 0
    text = capsys.readouterr().out
    assert "none" in text and "limp" in text


def test_schema_and_validate(tmp_path, capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert "push" in schema["properties"]
    assert main(["validate", str(write_scenario(tmp_path))]) == 0
    assert "ok (2 episodes" in capsys.readouterr().out


def test_an_episode_without_link_poses_has_the_same_metrics():
    """Learning trials skip the 100 Hz link poses; no summary value may depend on them."""
    import math
    import pickle

    import numpy as np

    from fallbench.config.scenario import Scenario
    from fallbench.run.runner import EpisodeRunner

    sc = Scenario.model_validate(dict(
        name="poses", robot="fullsize", simulators=["mujoco"], controllers=["tripod"],
        timestep_s=0.002, settle_s=0.2, duration_s=2.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[300], angles_deg=[20])))
    runner = EpisodeRunner(sc)
    spec = sc.episodes()[0]
    full, lean = runner.run(spec), runner.run(spec, link_poses=False)
    assert full.status == lean.status == "ok"
    # No metric read the link poses: they are built only now, when first read.
    assert {"link_pos_W", "link_quat_xyzw", "link_vel_W"} <= set(full.record.lazy)
    assert "link_pos_W" in full.record and "link_pos_W" not in full.record.arrays
    assert not math.isnan(full.record["link_pos_W"][0, 0, 0])
    assert "link_pos_W" in full.record.arrays and "link_pos_W" not in full.record.lazy
    imu = full.record.link_index(runner.robot.link("imu"))
    assert np.array_equal(full.record["link_vel_W"][:, imu], full.record["imu_vel_W"])
    # Every link's velocity at the pose rows: the derivative of its position there.
    rec = full.record
    pos, vel = rec["link_pos_W"], rec["link_vel_W"]
    rows = np.flatnonzero(~np.isnan(pos[:, 0, 0]))
    assert len(rows) > 50 and np.isfinite(vel[rows]).all()
    step = rows[1] - rows[0]
    fd = (pos[rows[1:]] - pos[rows[:-1]]) / (step * rec.timestep_s)
    mid = 0.5 * (vel[rows[1:]] + vel[rows[:-1]])
    assert np.median(np.abs(fd - mid)) < 0.02  # m/s (a 10 ms difference of the fall)
    # A record sent to another process takes them along, built.
    sent = pickle.loads(pickle.dumps(full.record))
    assert not sent.lazy and np.array_equal(sent["link_quat_xyzw"], full.record["link_quat_xyzw"],
                                            equal_nan=True)
    assert np.isnan(lean.record["link_pos_W"]).all()
    for key, value in full.row.items():
        other = lean.row[key]
        if key != "wall_s":
            assert value == other or (value != value and other != other), key  # NaN == NaN


def test_an_episode_whose_files_cannot_be_made_keeps_its_metrics(monkeypatch):
    """Serialising the .npz/.mcap happens in the worker, after the metrics: if it
    fails, the summary row comes back with the reason, not a lost episode."""
    import fallbench.run.results as results
    from fallbench.config.scenario import Scenario
    from fallbench.run.tasks import run_episode_files

    sc = Scenario.model_validate(dict(
        name="files", robot="fullsize", simulators=["mujoco"], controllers=["none"],
        timestep_s=0.002, settle_s=0.2, duration_s=1.5,
        push=dict(duration_s=0.1, magnitudes_N=[300], angles_deg=[0])))

    def broken(*args, **kwargs):
        raise OSError("no space left on device")

    monkeypatch.setattr(results, "episode_files", broken)
    result = run_episode_files((sc, sc.episodes()[0]))
    assert result.status == "ok" and result.files == {} and result.record is None
    assert result.row["peak_force_10ms_N"] > 0
    assert "files not written: OSError: no space left on device" in result.row["error"]
