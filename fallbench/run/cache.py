"""What an episode's result depends on: the key a rerun compares before reusing it.

:func:`episode_key` hashes everything that can change an episode's row or files:

- the versions of the plugin distributions that provide its simulator, robot,
  controller and the metrics (a new release of any of them reruns its episodes), and
  the contents of the files that define the simulator, the controller and the metric
  functions (so an edited plugin installed with ``pip install -e`` reruns them too);
- the resolved engine settings (the backend's settings model with every default
  filled in) and the resolved controller parameters (the robot's defaults, then the
  scenario's params): a changed default reruns the episodes it affects;
- the robot's files (``robot.yaml``, the URDF, its meshes) and the files the controller
  reads (its parameter store), by content;
- the scenario's push, trigger, settle and episode times, time step, seed.
"""

from __future__ import annotations

import hashlib
import inspect
import json
from pathlib import Path

from fallbench.config.scenario import EpisodeSpec, Scenario
from fallbench.core.plugins import is_robot_file

#: Bump when the metrics or the episode files change meaning: old episodes then rerun.
RESULTS_FORMAT = 4

_FILE_HASHES: dict[tuple[str, int, int], str] = {}


def file_hash(path: str | Path) -> str:
    """The content hash of a file (cached by path, size and modification time); "" if
    there is no such file."""
    path = Path(path)
    try:
        st = path.stat()
    except OSError:
        return ""
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
    if key not in _FILE_HASHES:
        _FILE_HASHES[key] = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    return _FILE_HASHES[key]


def source_hash(obj) -> str:
    """The content hash of the file that defines ``obj`` (a class or a function; "" for
    one without a source file)."""
    try:
        path = inspect.getsourcefile(inspect.unwrap(obj))
    except TypeError:  # a builtin, a partial
        return ""
    return file_hash(path) if path else ""


def episode_key(scenario: Scenario, spec: EpisodeSpec, manager, robot) -> str:
    """The cache key of one episode (see the module docstring)."""
    blob = json.dumps(episode_config(scenario, spec, manager, robot), sort_keys=True,
                      default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def episode_config(scenario: Scenario, spec: EpisodeSpec, manager, robot) -> dict:
    """Everything an episode's result depends on, resolved (see the module docstring)."""
    sim_entry = manager.registry("simulator").get(spec.simulator)
    ctrl_entry = manager.registry("controller").get(spec.controller.name)
    # A robot named by its robot.yaml (not a plugin) is its files, hashed below.
    robot_provider = (set() if is_robot_file(scenario.robot)
                      else {manager.registry("robot").get(scenario.robot).provider})
    controller = ctrl_entry.load()
    settings = sim_entry.load().Settings.model_validate(scenario.engine.get(spec.simulator, {}))
    params = controller.resolved_params(robot, spec.controller.params)
    # Every store the run may read (a directional controller: one per landing).
    stores = [controller.store_file(robot, setting, spec.simulator)
              for setting in controller.store_settings(params)]
    providers = {e.provider for e in manager.registry("metric").entries.values()}
    providers |= {sim_entry.provider, ctrl_entry.provider} | robot_provider
    code = [sim_entry.load(), controller, *(fn for _, fn in manager.providers())]
    relevant = {
        "results_format": RESULTS_FORMAT,
        "plugins": sorted({manager.versions.get(name, "?") for name in providers}),
        "metrics": [m.column for m in manager.metrics()],
        "code": sorted({source_hash(obj) for obj in code}),
        "robot": robot.name,
        "robot_files": {str(p.name): file_hash(p) for p in robot.description_files()},
        "simulator": spec.simulator,
        "engine": settings.model_dump(mode="json"),
        "timestep_s": spec.timestep_s,
        "controller": {"name": spec.controller.name, "label": spec.controller.display,
                       "params": params.model_dump(mode="json")},
        "controller_files": {str(store): file_hash(store) for store in stores
                             if store is not None},
        "settle_s": scenario.settle_s, "duration_s": scenario.duration_s,
        "seed": scenario.seed,
        "damage": scenario.damage.model_dump(mode="json"),
        "min_final_com_fraction": scenario.report.min_final_com_fraction,
        "push": scenario.push.model_dump(mode="json", exclude={"magnitudes_N", "angles_deg"}),
        "trigger": scenario.trigger.model_dump(mode="json"),
        "push_N": spec.push_N, "angle_deg": spec.angle_deg,
    }
    return json.loads(json.dumps(relevant, default=str))
