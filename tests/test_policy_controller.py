"""The policy controller: a small ONNX model built here runs through the normal runner on
every engine, gives the same episode as the same model acting in FallEnv, runs from
`fallbench run`, and a layout or model mismatch is one line before anything runs."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

onnx = pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")
pytest.importorskip("gymnasium")

from onnx import TensorProto, helper, numpy_helper  # noqa: E402

from fallbench.cli import main  # noqa: E402
from fallbench.config.scenario import Scenario  # noqa: E402
from fallbench.core.plugins import ENV_VAR, PluginManager, reset_plugin_manager  # noqa: E402
from fallbench.envs.fall_env import FallEnv  # noqa: E402
from fallbench.envs.layout import PolicyLayout, default_layout, sidecar_path  # noqa: E402
from fallbench.run.runner import EpisodeRunner  # noqa: E402
from fallbench_controllers.policy import OnnxPolicy  # noqa: E402

ENGINES = [e for e in ("mujoco", "pybullet", "dart")
           if PluginManager().registry("simulator").get(e).available]
N_OBS, N_ACT = 52, 20  # the full-size robot's default layout


def linear_onnx(path: Path, n_in: int, n_out: int, *, seed: int = 0, batched: bool = True
                ) -> Path:
    """A tanh(W x + b) policy, with small random weights, as an ONNX file."""
    rng = np.random.default_rng(seed)
    W = (rng.normal(size=(n_in, n_out)) * 0.05).astype(np.float32)
    b = (rng.normal(size=n_out) * 0.3).astype(np.float32)
    shape_in, shape_out = (["batch", n_in], ["batch", n_out]) if batched else ([n_in], [n_out])
    x = helper.make_tensor_value_info("obs", TensorProto.FLOAT, shape_in)
    y = helper.make_tensor_value_info("action", TensorProto.FLOAT, shape_out)
    nodes = [helper.make_node("MatMul", ["obs" if batched else "obs2", "W"], ["xw"]),
             helper.make_node("Add", ["xw", "b"], ["pre"]),
             helper.make_node("Tanh", ["pre"], ["pre_action"]),
             helper.make_node("Identity", ["pre_action"], ["action"])]
    inits = [numpy_helper.from_array(W, "W"), numpy_helper.from_array(b, "b")]
    if not batched:
        nodes[-1] = helper.make_node("Reshape", ["pre_action", "out_shape"], ["action"])
        nodes.insert(0, helper.make_node("Reshape", ["obs", "in_shape"], ["obs2"]))
        inits += [numpy_helper.from_array(np.array([1, n_in], np.int64), "in_shape"),
                  numpy_helper.from_array(np.array([n_out], np.int64), "out_shape")]
    graph = helper.make_graph(nodes, "linear_policy", [x], [y], inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path


@pytest.fixture(autouse=True)
def default_plugins(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    reset_plugin_manager()
    yield
    reset_plugin_manager()


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> Path:
    return linear_onnx(tmp_path_factory.mktemp("policy") / "linear.onnx", N_OBS, N_ACT)


def scenario(model_path, simulators=("mujoco",), **params) -> dict:
    return {"name": "policy_test", "robot": "fullsize", "simulators": list(simulators),
            "controllers": ["none", {"name": "policy", "label": "linear",
                                     "params": {"model_path": str(model_path), **params}}],
            "timestep_s": 0.001, "settle_s": 0.3, "duration_s": 0.6, "mcap": False,
            "push": {"duration_s": 0.1, "magnitudes_N": [300], "angles_deg": [20]}}


@pytest.mark.parametrize("engine", ENGINES)
def test_the_runner_and_the_env_give_the_same_episode(model, engine):
    """The policy controller in the runner, and the same model acting in FallEnv: the
    same observations and actions, so the same episode, bit for bit."""
    sc = scenario(model, [engine])
    runner = EpisodeRunner(Scenario.model_validate(sc))
    spec = [e for e in Scenario.model_validate(sc).episodes() if e.controller.name == "policy"][0]
    result = runner.run(spec, link_poses=False)
    assert result.status == "ok", result.row["error"]
    info = json.loads(result.row["controller_info"])
    assert info["ticks"] == 25  # 0.5 s after the trigger at 50 Hz
    assert info["model_sha256"] and info["layout_source"] == "the robot's default layout"
    assert result.row["landing_as_intended"] == "unchecked"

    policy = OnnxPolicy(model)
    env = FallEnv(sc, engine, rest=False)
    obs, _ = env.reset(options={"push_N": 300.0, "angle_deg": 20.0})
    done = False
    while not done:
        obs, reward, done, _, end = env.step(policy(obs).astype(np.float32))
    for column in ("peak_force_N", "impulse_Ns", "final_com_height_m", "max_kinetic_energy_J",
                   "peak_joint_torque_fraction", "min_com_height_m"):
        assert end["metrics"][column] == result.row[column], column
    assert end["metrics"]["contact_order"] == result.row["contact_order"]
    # the policy acted: the episode is not the one without control
    none = runner.run([e for e in Scenario.model_validate(sc).episodes()
                       if e.controller.name == "none"][0], link_poses=False)
    assert none.row["impulse_Ns"] != result.row["impulse_Ns"]


def test_fallbench_run_with_a_sidecar_layout(tmp_path, capsys):
    """A layout file beside the model (a subset of joints, 25 Hz, fewer observations);
    `fallbench run` writes the policy's row."""
    layout = PolicyLayout(observation=["imu_gravity_B/x", "imu_gravity_B/y", "imu_gravity_B/z",
                                       "imu_angvel_radps_B/y", "foot_contact/left",
                                       "foot_contact/right", "previous_action/l_knee"],
                          action=["l_knee", "r_knee", "l_hip_pitch", "r_hip_pitch"],
                          control_rate_Hz=25.0, action_scale_rad=1.5)
    path = linear_onnx(tmp_path / "knees.onnx", 7, 4, seed=2, batched=False)
    layout.save(sidecar_path(path))
    sc = tmp_path / "policy.yaml"
    data = {**scenario(path, ["mujoco"]), "report": {"skip": ["single_push", "strategies"]}}
    sc.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["run", str(sc), "--out", str(out), "--workers", "1"]) == 0, \
        capsys.readouterr().err
    with (out / "summary.csv").open() as f:
        rows = [r for r in csv.DictReader(f) if r["controller"] == "linear"]
    assert [r["simulator"] for r in rows] == ["mujoco"]
    for row in rows:
        assert row["status"] == "ok", row["error"]
        info = json.loads(row["controller_info"])
        assert info["ticks"] == 13 and info["layout_source"] == str(sidecar_path(path))


@pytest.mark.parametrize(("params", "field", "words"), [
    ({"model_path": "{missing}"}, "model_path", "no such ONNX file"),
    ({"model_path": "{garbage}"}, "model_path", "not a valid ONNX model"),
    ({"observation_layout": ["imu_gravity_B/z"]}, "observation_layout",
     "input 'obs' has 52 values, the layout (params) declares 1"),
    ({"action_layout": ["l_knee", "r_knee"]}, "action_layout",
     "output 'action' has 20 values, the layout (params) declares 2"),
    ({"action_layout": ["l_knee"] * 19 + ["elbow"]}, "action_layout", "no joint 'elbow'"),
    ({"observation_layout": ["joint_pos_rad/neck"] * 52}, "observation_layout",
     "no joint 'neck'"),
    ({"model_sha256": "0123456789abcdef"}, "model_sha256", "not the pinned one"),
    ({"control_rate_Hz": 0}, "control_rate_Hz", "greater than 0"),
])
def test_a_mismatch_is_one_line_before_anything_runs(model, tmp_path, capsys, params, field,
                                                      words):
    garbage = tmp_path / "garbage.onnx"
    garbage.write_bytes(b"not a model")
    params = {k: (v.format(missing=tmp_path / "none.onnx", garbage=garbage)
                  if isinstance(v, str) else v) for k, v in params.items()}
    data = scenario(model)
    data["controllers"][1]["params"].update(params)
    sc = tmp_path / "bad.yaml"
    sc.write_text(yaml.safe_dump(data))
    for argv in (["validate", str(sc)], ["run", str(sc), "--out", str(tmp_path / "out")]):
        assert main(argv) == 2
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
        assert lines[0].startswith(f"{sc}: controllers[1].params.{field}: "), lines[0]
        assert words in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


def test_a_bad_layout_file_is_one_line(model, tmp_path, capsys):
    bad = tmp_path / "layout.json"
    bad.write_text(json.dumps({"observation": ["imu_gravity_B/z"], "action": ["l_knee"],
                               "control_rate_Hz": "fast"}))
    data = scenario(model, layout_path=str(bad))
    sc = tmp_path / "bad.yaml"
    sc.write_text(yaml.safe_dump(data))
    assert main(["validate", str(sc)]) == 2
    line = capsys.readouterr().err.strip()
    assert line.startswith(f"{sc}: controllers[1].params.layout_path: {bad}: control_rate_Hz"), \
        line


def test_the_model_hash_is_in_the_resolved_params(model, tmp_path):
    """A retrained model at the same path changes the episode's cache key."""
    from fallbench.run.cache import episode_key

    sc = Scenario.model_validate(scenario(model))
    runner = EpisodeRunner(sc)
    spec = [e for e in sc.episodes() if e.controller.name == "policy"][0]
    key = episode_key(sc, spec, runner.pm, runner.robot)
    other = linear_onnx(tmp_path / "other.onnx", N_OBS, N_ACT, seed=7)
    model_copy = tmp_path / "linear.onnx"
    model_copy.write_bytes(model.read_bytes())
    sc2 = Scenario.model_validate(scenario(model_copy))
    spec2 = [e for e in sc2.episodes() if e.controller.name == "policy"][0]
    key2 = episode_key(sc2, spec2, runner.pm, runner.robot)
    model_copy.write_bytes(other.read_bytes())
    assert episode_key(sc2, spec2, runner.pm, runner.robot) != key2
    assert key != key2  # another path: another key
    assert default_layout(runner.robot).observation == \
        runner.pm.controller("policy").resolved_params(
            runner.robot, {"model_path": str(model)}).observation_layout


def nan_onnx(path: Path) -> Path:
    """A model whose every action is NaN (its weights are)."""
    x = helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["batch", N_OBS])
    y = helper.make_tensor_value_info("action", TensorProto.FLOAT, ["batch", N_ACT])
    W = np.full((N_OBS, N_ACT), np.nan, np.float32)
    graph = helper.make_graph([helper.make_node("MatMul", ["obs", "W"], ["action"])], "nan",
                              [x], [y], [numpy_helper.from_array(W, "W")])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.save(model, str(path))
    return path


def test_a_broken_model_or_an_unreachable_rate_is_the_episodes_error(model, tmp_path):
    """A model giving only non-finite actions would run as `none` (each joint holds its
    posture): its episode is an error; so is a control rate the time step cannot keep."""
    runner = EpisodeRunner(Scenario.model_validate(scenario(nan_onnx(tmp_path / "nan.onnx"))))
    result = runner.run(runner.scenario.episodes()[1])
    assert result.status == "error"
    assert "non-finite actions on each of its first 10 ticks" in result.row["error"]
    runner = EpisodeRunner(Scenario.model_validate(scenario(model, control_rate_Hz=3000.0)))
    result = runner.run(runner.scenario.episodes()[1])
    assert result.status == "error"
    assert "control_rate_Hz: 3000 Hz is not a whole number of 0.001 s" in result.row["error"]
    runner = EpisodeRunner(Scenario.model_validate(scenario(model, control_rate_Hz=500.0)))
    result = runner.run(runner.scenario.episodes()[1])
    assert result.status == "ok"
    assert json.loads(result.row["controller_info"])["control_rate_used_Hz"] == 500.0
