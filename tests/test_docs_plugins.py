"""docs/plugins.md: its one-file plugin runs a real episode, its pyproject snippet parses."""

from __future__ import annotations

import importlib
import re
import sys
from pathlib import Path

import pytest
import yaml

from fallbench.config.scenario import Scenario, check_scenario_plugins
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


@pytest.fixture
def plugin_module(tmp_path, monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    (tmp_path / "my_fallbench_plugin.py").write_text(titled("python", "my_fallbench_plugin.py"))
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("my_fallbench_plugin", None)
    module = importlib.import_module("my_fallbench_plugin")
    yield module
    sys.modules.pop("my_fallbench_plugin", None)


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
