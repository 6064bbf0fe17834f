"""Bad input: exit code 2 and exactly one ``FILE: FIELD: problem`` line, never a traceback."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import fallbench
from fallbench.cli import main
from fallbench.core.plugins import ENV_VAR, PluginManager, reset_plugin_manager

VALID = {
    "name": "bad_input",
    "description": "a valid scenario that each test breaks in one place",
    "robot": "fullsize",
    "simulators": ["mujoco"],
    "controllers": ["none", "limp"],
    "timestep_s": 0.001,
    "settle_s": 0.5,
    "duration_s": 3.0,
    "seed": 0,
    "push": {"body": "trunk", "duration_s": 0.1, "magnitudes_N": [280], "angles_deg": [0]},
}


@pytest.fixture(autouse=True)
def default_plugins(monkeypatch):
    """Every test starts and ends with the default (entry-point) plugin manager."""
    monkeypatch.delenv(ENV_VAR, raising=False)
    reset_plugin_manager()
    yield
    reset_plugin_manager()


def scenario(**changes) -> dict:
    data = yaml.safe_load(yaml.safe_dump(VALID))
    for key, value in changes.items():
        target = data
        *parents, leaf = key.split(".")
        for part in parents:
            target = target[part]
        target[leaf] = value
    return data


def write(tmp_path: Path, data: dict | str) -> Path:
    path = tmp_path / "scenario.yaml"
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def bad_input_line(capsys, path: Path, tmp_path: Path) -> str:
    """Run ``validate`` and ``run`` on ``path``; both must give the same single line."""
    lines = []
    for argv in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "out")]):
        code = main(argv)
        captured = capsys.readouterr()
        assert code == 2, (argv, captured.err)
        stderr = captured.err.strip()
        assert stderr and len(stderr.splitlines()) == 1, stderr
        assert "Traceback" not in captured.err + captured.out
        assert stderr.startswith(f"{path}: "), stderr
        lines.append(stderr)
    assert not (tmp_path / "out").exists(), "bad input must stop the run before any output"
    assert lines[0] == lines[1]
    return lines[0]


def test_the_base_scenario_is_valid(tmp_path, capsys):
    path = write(tmp_path, scenario())
    assert main(["validate", str(path)]) == 0
    assert "ok" in capsys.readouterr().out


def test_yaml_syntax_error(tmp_path, capsys):
    path = write(tmp_path, "name: broken\nrobot: fullsize\n  simulators: [mujoco\n")
    line = bad_input_line(capsys, path, tmp_path)
    assert "YAML syntax error" in line
    assert "line 3" in line


def test_not_a_mapping(tmp_path, capsys):
    line = bad_input_line(capsys, write(tmp_path, "- just\n- a list\n"), tmp_path)
    assert "mapping" in line


@pytest.mark.parametrize("key, field", [
    ("timestep", "timestep"),
    ("push.magnitude_N", "push.magnitude_N"),
])
def test_unknown_key(tmp_path, capsys, key, field):
    path = write(tmp_path, scenario(**{key: 0.001}))
    line = bad_input_line(capsys, path, tmp_path)
    assert f": {field}: " in line
    assert "unknown key" in line


def test_an_exponent_yaml_reads_as_text_says_how_to_write_it(tmp_path, capsys):
    text = yaml.safe_dump(scenario(), sort_keys=False).replace("- 280", "- 1e3")
    line = bad_input_line(capsys, write(tmp_path, text), tmp_path)
    assert ": push.magnitudes_N[0]: " in line and "write 1.0e+3" in line


def test_wrong_type(tmp_path, capsys):
    line = bad_input_line(capsys, write(tmp_path, scenario(duration_s="fast")), tmp_path)
    assert ": duration_s: " in line
    assert "'fast'" in line


@pytest.mark.parametrize("value", [0, -1.0])
@pytest.mark.parametrize("field, key", [
    ("duration_s", "duration_s"),
    ("timestep_s", "timestep_s"),
    ("push.duration_s", "push.duration_s"),
    ("push.magnitudes_N[1]", "push.magnitudes_N"),
])
def test_zero_or_negative(tmp_path, capsys, field, key, value):
    changed = [280, value] if key == "push.magnitudes_N" else value
    line = bad_input_line(capsys, write(tmp_path, scenario(**{key: changed})), tmp_path)
    assert f": {field}: " in line
    assert "greater than 0" in line


@pytest.mark.parametrize("field, key, value", [
    ("duration_s", "duration_s", float("inf")),
    ("settle_s", "settle_s", float("nan")),
    ("push.magnitudes_N[0]", "push.magnitudes_N", [float("inf")]),
])
def test_not_finite(tmp_path, capsys, field, key, value):
    line = bad_input_line(capsys, write(tmp_path, scenario(**{key: value})), tmp_path)
    assert f": {field}: " in line
    assert "finite" in line


def test_not_utf8(tmp_path, capsys):
    path = tmp_path / "scenario.yaml"
    path.write_bytes(b"name: \xff\xfe\n")
    assert "UTF-8" in bad_input_line(capsys, path, tmp_path)


def test_unknown_simulator_suggests_the_close_name(tmp_path, capsys):
    line = bad_input_line(capsys, write(tmp_path, scenario(simulators=["mujocoo"])), tmp_path)
    assert ": simulators[0]: " in line
    assert "did you mean 'mujoco'" in line


def test_unknown_controller(tmp_path, capsys):
    path = write(tmp_path, scenario(controllers=["none", "tripodd"]))
    line = bad_input_line(capsys, path, tmp_path)
    assert ": controllers[1]: " in line
    assert "unknown controller 'tripodd'" in line


def test_unknown_robot(tmp_path, capsys):
    line = bad_input_line(capsys, write(tmp_path, scenario(robot="fullsise")), tmp_path)
    assert ": robot: " in line
    assert "did you mean 'fullsize'" in line


def test_unknown_push_body(tmp_path, capsys):
    line = bad_input_line(capsys, write(tmp_path, scenario(**{"push.body": "tail"})), tmp_path)
    assert ": push.body: " in line


def test_bad_controller_params(tmp_path, capsys):
    path = write(tmp_path, scenario(controllers=[{"name": "none", "params": {"foo": 1}}]))
    line = bad_input_line(capsys, path, tmp_path)
    assert ": controllers[0].params.foo: " in line
    assert "unknown key" in line


def test_controller_params_not_a_mapping(tmp_path, capsys):
    path = write(tmp_path, scenario(controllers=[{"name": "none", "params": 5}]))
    assert ": controllers[0].params: " in bad_input_line(capsys, path, tmp_path)


def test_controller_entry_neither_name_nor_mapping(tmp_path, capsys):
    line = bad_input_line(capsys, write(tmp_path, scenario(controllers=[5])), tmp_path)
    assert ": controllers[0]: " in line


def test_duplicate_controller_labels(tmp_path, capsys):
    line = bad_input_line(capsys, write(tmp_path, scenario(controllers=["none", "none"])),
                          tmp_path)
    assert ": controllers: " in line
    assert "label" in line


def test_engine_settings_for_a_simulator_not_run(tmp_path, capsys):
    path = write(tmp_path, scenario(engine={"pybullet": {"friction": 0.8}}))
    assert ": engine.pybullet: " in bad_input_line(capsys, path, tmp_path)


def test_missing_file(tmp_path, capsys):
    path = tmp_path / "no_such_scenario.yaml"
    assert "file not found" in bad_input_line(capsys, path, tmp_path)


class GhostEngine:
    """A plugin providing a simulator whose engine package is not installed."""

    @fallbench.hookimpl
    def register_simulators(self, register):
        register("ghost", "fallbench_no_such_engine.sim:GhostSimulator",
                 requires=("fallbench_no_such_engine",),
                 install_hint="pip install ghost-engine")


def test_missing_engine_package_gives_the_install_hint(tmp_path, capsys):
    reset_plugin_manager(PluginManager(plugins=[GhostEngine()]))
    path = write(tmp_path, scenario(simulators=["ghost"]))
    line = bad_input_line(capsys, path, tmp_path)
    assert ": simulators[0]: " in line
    assert "fallbench_no_such_engine" in line
    assert "pip install ghost-engine" in line


def test_console_script_exits_2_without_traceback(tmp_path):
    path = write(tmp_path, scenario(duration_s=-3))
    env = {k: v for k, v in os.environ.items() if k != ENV_VAR}
    proc = subprocess.run([sys.executable, "-m", "fallbench.cli", "validate", str(path)],
                          capture_output=True, text=True, timeout=60, env=env)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().startswith(f"{path}: duration_s: ")


# The learning section is part of the scenario: `validate` checks it all ------------------
@pytest.mark.parametrize("learning, field, words", [
    ({"learner": "cma", "learner_params": {"sigma0": -1}}, "learning.learner_params",
     "greater than 0"),
    ({"learner": "nope"}, "learning.learner", "unknown learner"),
    ({"controller": "tripod", "controller_params": {"swing_s": "fast"}},
     "learning.controller_params.swing_s", "valid number"),
    ({"controller": "tripod", "scales": {"step_z_m": 0.1}}, "learning.scales",
     "not learnable parameters of tripod"),
    ({"controller": "knee"}, "learning.controller", "declares no learnable parameters"),
])
def test_the_learning_section_is_validated(tmp_path, capsys, learning, field, words):
    pytest.importorskip("placo")
    path = write(tmp_path, scenario(learning=learning, controllers=["none", "tripod"]))
    assert main(["validate", str(path)]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert f": {field}" in line and words in line, line


def test_every_name_pattern_is_said_in_words():
    """A name that does not match its schema's pattern is told what a name may hold; a
    pattern missing from NAME_PATTERNS would be quoted as a regular expression."""
    from fallbench.config.learning import IDENTIFIER
    from fallbench.config.scenario import ROBOT
    from fallbench.core.robot import RobotMeta
    from fallbench.core.validation import NAME_PATTERNS

    robot_name = next(m.pattern for m in RobotMeta.model_fields["name"].metadata
                      if hasattr(m, "pattern"))
    assert {IDENTIFIER, ROBOT, robot_name} <= set(NAME_PATTERNS)
