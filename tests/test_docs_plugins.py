"""docs/plugins.md: every example runs. The one-file plugin runs a real episode, each
hook's example registers and does what the guide says, the pyproject snippet parses."""

from __future__ import annotations

import importlib
import json
import re
import sys
from pathlib import Path

import pytest
import yaml

from fallbench.config.scenario import Scenario
from fallbench.config.validate import check_scenario_plugins
from fallbench.core.plugins import ENV_VAR, PluginManager

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    tomllib = pytest.importorskip("tomli")

DOC = Path(__file__).resolve().parents[1] / "docs" / "plugins.md"
FENCE = re.compile(r"^```(?P<info>[^\n]*)\n(?P<body>.*?)^```\s*$", re.M | re.S)


def blocks(lang: str) -> list[tuple[str, str]]:
    """(info string, body) of every fenced block in the guide in language ``lang``."""
    out = []
    for m in FENCE.finditer(DOC.read_text()):
        info = m["info"].strip()
        if info.split(" ")[0] == lang:
            out.append((info, m["body"]))
    return out


def titled(lang: str, title: str) -> str:
    found = [body for info, body in blocks(lang) if f'title="{title}"' in info]
    assert len(found) == 1, f"docs/plugins.md needs one ```{lang} title=\"{title}\"``` block"
    return found[0]


def load_example(tmp_path, monkeypatch, title: str):
    """The guide's ``title`` block as an imported module."""
    monkeypatch.delenv(ENV_VAR, raising=False)
    name = title.removesuffix(".py")
    (tmp_path / title).write_text(titled("python", title))
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop(name, None)
    return importlib.import_module(name)


@pytest.fixture
def plugin_module(tmp_path, monkeypatch):
    yield load_example(tmp_path, monkeypatch, "my_fallbench_plugin.py")
    sys.modules.pop("my_fallbench_plugin", None)


def hook_sections() -> dict[str, str]:
    """``register_x`` -> the text of its section in the guide."""
    text = DOC.read_text()
    parts = re.split(r"^### `(register_\w+)`\n", text, flags=re.M)
    return {parts[i]: parts[i + 1].split("\n## ")[0] for i in range(1, len(parts), 2)}


def test_every_hook_section_has_an_example_that_implements_it():
    from fallbench.core import hookspecs

    sections = hook_sections()
    assert set(sections) == {n for n in dir(hookspecs) if n.startswith("register_")}
    for hook, text in sections.items():
        examples = [m["body"] for m in FENCE.finditer(text)
                    if m["info"].startswith("python title=")]
        assert any(f"def {hook}(" in body for body in examples), f"{hook}: no example"


def small_scenario(**changes) -> Scenario:
    return Scenario.model_validate({
        "name": "docs", "robot": "fullsize", "simulators": ["mujoco"], "controllers": ["none"],
        "timestep_s": 0.001, "settle_s": 0.2, "duration_s": 1.6, "mcap": False,
        "push": {"body": "trunk", "duration_s": 0.1, "magnitudes_N": [300],
                 "angles_deg": [0]}, **changes})


def test_one_file_plugin_runs_an_episode_on_mujoco(plugin_module):
    pytest.importorskip("mujoco")
    from fallbench.run.runner import EpisodeRunner

    manager = PluginManager(plugins=[plugin_module])
    entry = manager.registry("controller").get("crouch")
    assert entry.provider == "my_fallbench_plugin"
    scenario = Scenario.model_validate({
        "name": "docs_crouch", "robot": "fullsize", "simulators": ["mujoco"],
        "controllers": ["none", {"name": "crouch", "params": {"knee_rad": 1.4}}],
        "timestep_s": 0.001, "settle_s": 0.2, "duration_s": 0.3, "mcap": False,
        "push": {"body": "trunk", "duration_s": 0.1, "magnitudes_N": [240],
                 "angles_deg": [0]},
    })
    check_scenario_plugins(scenario, "docs_crouch.yaml", manager=manager)
    runner = EpisodeRunner(scenario, manager=manager)
    knee = runner.robot.joint_names.index("l_knee")
    standing = runner.robot.standing_posture()["l_knee"]
    final = {}
    for spec in scenario.episodes():
        result = runner.run(spec)
        assert result.status == "ok", result.row["error"]
        final[spec.controller.display] = float(result.record["joint_pos_rad"][-1, knee])
    # Without control the knee stays near its standing angle; crouch bends it well past.
    assert abs(final["none"] - standing) < 0.3
    assert final["crouch"] > standing + 0.4
    assert final["crouch"] > final["none"] + 0.4


def test_one_file_plugin_params_are_validated(plugin_module):
    manager = PluginManager(plugins=[plugin_module])
    crouch = manager.controller("crouch")
    assert crouch.Params().knee_rad > 0
    with pytest.raises(ValueError):
        crouch.Params.model_validate({"knee_deg": 70})


def test_pyproject_snippet_parses_and_declares_the_entry_point():
    data = tomllib.loads(titled("toml", "pyproject.toml"))
    assert data["project"]["entry-points"]["fallbench"] == {"crouch": "my_fallbench_plugin"}


def test_yaml_snippets_parse_and_scenario_is_valid(plugin_module):
    snippets = [yaml.safe_load(body) for _, body in blocks("yaml")]
    assert snippets
    scenario = Scenario.model_validate(snippets[-1])
    names = [spec.name for spec in scenario.controller_specs()]
    assert "crouch" in names
    manager = PluginManager(plugins=[plugin_module])
    check_scenario_plugins(scenario, "crouch_push.yaml", manager=manager)


def test_every_python_snippet_compiles():
    snippets = blocks("python")
    assert len(snippets) >= 4
    for i, (_, body) in enumerate(snippets):
        compile(body, f"docs/plugins.md python block {i}", "exec")


# One tested example per hook ----------------------------------------------------------
def test_simulator_example_is_a_mujoco_variant(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    from fallbench.run.runner import EpisodeRunner

    module = load_example(tmp_path, monkeypatch, "stiff_mujoco.py")
    manager = PluginManager(plugins=[module])
    sc = small_scenario(simulators=["mujoco", "mujoco_stiff"])
    check_scenario_plugins(sc, "docs.yaml", manager=manager)
    runner = EpisodeRunner(sc, manager=manager)
    assert runner.simulator("mujoco_stiff").report()["solref"][0] == 0.002
    rows = {spec.simulator: runner.run(spec).row for spec in sc.episodes()}
    assert rows["mujoco_stiff"]["status"] == "ok"
    # stiffer contacts, the same fall: raw peaks apart, impulses close
    assert rows["mujoco_stiff"]["peak_force_N"] != rows["mujoco"]["peak_force_N"]
    assert rows["mujoco_stiff"]["impulse_Ns"] == pytest.approx(rows["mujoco"]["impulse_Ns"],
                                                                rel=0.2)


def test_robot_example_registers_a_robot_from_its_folder(tmp_path, monkeypatch):
    import shutil

    src = PluginManager().robot("fullsize")()
    shutil.copytree(src.root, tmp_path / "my_robot", ignore=shutil.ignore_patterns("*.py"))
    module = load_example(tmp_path, monkeypatch, "my_robot_plugin.py")
    robot = PluginManager(plugins=[module]).robot("my_robot")()
    assert robot.name == "fullsize" and robot.root == tmp_path / "my_robot"


def test_learnable_controller_example_is_learned(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    from fallbench.cli import main
    from fallbench.core.plugins import reset_plugin_manager

    module = load_example(tmp_path, monkeypatch, "squat_plugin.py")
    reset_plugin_manager(PluginManager(plugins=[module]))
    try:
        data = small_scenario(controllers=["squat"]).model_dump(mode="json")
        data["learning"] = {"controller": "squat", "learner": "cma", "trials": 2}
        path = tmp_path / "squat.yaml"
        path.write_text(yaml.safe_dump(data))
        assert main(["learn", str(path), "--out", str(tmp_path / "out"), "--workers", "1",
                     "--no-install"]) == 0
    finally:
        reset_plugin_manager()
    store = json.loads((tmp_path / "out" / "learn_cma" / "squat-fullsize-mujoco.json")
                       .read_text())
    assert store["entries"][0]["provenance"]["trials"] == 2


def test_learner_example_lowers_a_cost(tmp_path, monkeypatch):
    import numpy as np

    module = load_example(tmp_path, monkeypatch, "random_search.py")
    learner = PluginManager(plugins=[module]).learner("random_search")(np.zeros(2), seed=0)
    cost = lambda x: float(np.sum((np.asarray(x) - 1.0) ** 2))  # noqa: E731
    learner.prime(cost(np.zeros(2)))
    for _ in range(60):
        x = learner.ask()
        learner.tell(x, cost(x))
    assert learner.best()[1] < 0.5 * cost(np.zeros(2))


def test_executor_example_runs_tasks(tmp_path, monkeypatch):
    from fallbench.core.executor import map_tasks

    module = load_example(tmp_path, monkeypatch, "inline_executor.py")
    with PluginManager(plugins=[module]).executor("inline")() as executor:
        out = sorted(map_tasks(executor, abs, [("a", -2), ("b", 3)]))
    assert out == [("a", True, 2), ("b", True, 3)]


def test_metric_and_report_examples_reach_the_summary_and_the_folder(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    import csv

    from fallbench.cli import main
    from fallbench.core.plugins import reset_plugin_manager

    metric = load_example(tmp_path, monkeypatch, "tilt_metric.py")
    report = load_example(tmp_path, monkeypatch, "count_report.py")
    reset_plugin_manager(PluginManager(plugins=[metric, report]))
    try:
        path = tmp_path / "tilt.yaml"
        path.write_text(yaml.safe_dump(small_scenario().model_dump(mode="json")))
        out = tmp_path / "out"
        assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    finally:
        reset_plugin_manager()
    with (out / "summary.csv").open(newline="") as f:
        (row,) = list(csv.DictReader(f))
    assert 45.0 < float(row["max_trunk_tilt_deg"]) <= 180.0  # `none` falls over
    assert (out / "episode_count.md").read_text() == "mujoco: 1 episodes\n"
