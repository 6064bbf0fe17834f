"""Check a scenario against the registered plugins and its robot, before anything runs.

:func:`check_scenario_plugins` checks every name (robot, simulators, controllers, the
learner), every parameter model merged with the robot's defaults (controller params,
engine settings, learner params, the learning section's fixed controller params and
scales), the files a parameter names (an explicit store must exist and be a valid
store), and that an episode's recording fits in memory.
"""

from __future__ import annotations

from pydantic import ValidationError

from fallbench.config.scenario import Scenario
from fallbench.core.validation import format_validation_error
from fallbench.errors import InputError, MissingDependencyError, NotARobotFile, PluginError

#: Memory an episode's recording may take (its raw and derived arrays), bytes.
EPISODE_MEMORY_LIMIT_BYTES = 4 * 2**30
#: float64 values recorded per step besides the per-joint and per-link ones
_PER_STEP = 1 + 13 + 3 + 11 + 7  # time, base state, push, CoM/energy, IMU series
_PER_JOINT = 2  # position, velocity
_PER_LINK = 1 + 3 + 4 + 3  # contact force, link position, orientation, velocity


def episode_bytes(scenario: Scenario, n_joints: int, n_links: int) -> int:
    """The memory one episode of the scenario records (at its smallest time step)."""
    steps = max(scenario.steps_per_episode(dt) for dt in scenario.timesteps_s)
    return 8 * steps * (_PER_STEP + _PER_JOINT * n_joints + _PER_LINK * n_links)


def _gb(n: int) -> str:
    return f"{n / 1e9:.1f} GB"


def check_scenario_plugins(scenario: Scenario, source: str, manager=None) -> None:
    """Check names against the registries and every parameter model (see the module)."""
    from fallbench.core.plugins import get_plugin_manager

    pm = manager or get_plugin_manager()

    def load(kind: str, name: str, field: str):
        try:
            return pm.registry(kind).load(name)
        except (PluginError, MissingDependencyError) as exc:
            raise InputError.at(source, field, str(exc)) from None

    try:
        robot = pm.robot(scenario.robot)()
    except (PluginError, MissingDependencyError) as exc:
        raise InputError.at(source, "robot", str(exc)) from None
    except NotARobotFile:
        raise InputError.at(source, "robot", (
            f"{scenario.robot} is a scenario, not a robot.yaml: give a robot's name "
            "(`fallbench plugins` lists them) or its robot.yaml")) from None
    check_robot_controllers(robot, pm)
    if scenario.push.body not in robot.meta.roles and scenario.push.body not in robot.link_names:
        raise InputError.at(source, "push.body", (
            f"'{scenario.push.body}' is neither a role nor a link of robot '{robot.name}' "
            f"(roles: {', '.join(sorted(robot.meta.roles))})"))
    need = episode_bytes(scenario, len(robot.joint_names), len(robot.link_names))
    if need > EPISODE_MEMORY_LIMIT_BYTES:
        dt = min(scenario.timesteps_s)
        raise InputError.at(source, "duration_s", (
            f"an episode would record {scenario.steps_per_episode(dt)} steps of "
            f"{dt:g} s, about {_gb(need)} in memory (the limit is "
            f"{_gb(EPISODE_MEMORY_LIMIT_BYTES)}): shorten settle_s or duration_s, or "
            "lengthen timestep_s"))
    sims = {}
    for i, name in enumerate(scenario.simulators):
        sims[name] = load("simulator", name, f"simulators[{i}]")
    for i, spec in enumerate(scenario.controller_specs()):
        field = f"controllers[{i}]"
        cls = load("controller", spec.name, field)
        missing = robot.missing(cls.needs)
        if missing:
            raise InputError.at(source, field, (
                f"{spec.name} needs {', '.join(missing)} in {robot.source} (the joint of each "
                "function, and its sign; see docs/robots.md)"))
        params = check_controller_params(cls, robot, spec.params, source, f"{field}.params")
        check_learnable_sources(cls, params, pm, source, f"{field}.params")
        for sim in scenario.simulators:
            check_controller_files(cls, robot, params, sim, source, f"{field}.params")
        check_controller_builds(cls, robot, spec.params, source, field)
    for name, settings in scenario.engine.items():
        if name not in sims:
            known = ", ".join(scenario.simulators)
            raise InputError.at(source, f"engine.{name}", (
                f"settings for a simulator this scenario does not run (it runs: {known})"))
        try:
            resolved = sims[name].Settings.model_validate(settings)
        except ValidationError as exc:
            raise format_validation_error(source, exc, f"engine.{name}", keys=(
                f"`fallbench schema {name}` lists its settings")) from None
        for dt in scenario.timesteps_s:
            problem = resolved.timestep_problem(dt)
            if problem:
                raise InputError.at(source, f"engine.{name}.{problem[0]}", problem[1])
    check_report(scenario, source, pm)
    check_learning(scenario, source, pm, robot)


def check_report(scenario: Scenario, source: str, pm) -> None:
    """The ``report:`` section: the reports it writes or skips are registered ones, and
    a baseline it names is one of the scenario's controllers (by label)."""
    spec = scenario.report
    registry = pm.registry("report")
    for key in ("write", "skip"):
        for i, name in enumerate(getattr(spec, key)):
            if name not in registry.entries:
                raise InputError.at(source, f"report.{key}[{i}]", registry.unknown_message(name))
    labels = [c.display for c in scenario.controller_specs()]
    default = type(spec).model_fields["baseline"].default  # no baseline run: no ratios
    if spec.baseline != default and spec.baseline not in labels:
        raise InputError.at(source, "report.baseline", (
            f"'{spec.baseline}' is not a controller of this scenario (its labels: "
            f"{', '.join(labels)})"))


def check_robot_controllers(robot, manager=None) -> None:
    """robot.yaml's ``controllers:`` section: every name a registered controller, its
    defaults valid parameters of it (whether or not a scenario runs it)."""
    from fallbench.core.plugins import get_plugin_manager

    pm = manager or get_plugin_manager()
    where = str(robot.source)
    registry = pm.registry("controller")
    for name, defaults in robot.meta.controllers.items():
        if name not in registry.entries:
            raise InputError.at(where, f"controllers.{name}", registry.unknown_message(name))
        try:
            cls = registry.load(name)
        except (PluginError, MissingDependencyError):
            continue  # not installed here: its defaults cannot be checked, nor used
        try:
            cls.Params.model_validate(defaults)
        except ValidationError as exc:
            raise format_validation_error(where, exc, f"controllers.{name}",
                                          keys=_params_keys(name)) from None


def check_controller_params(cls, robot, params: dict, source: str, field: str):
    """The controller's parameters, the robot's defaults merged in, validated."""
    defaults = robot.controller_defaults(cls.name)
    try:
        cls.Params.model_validate(defaults)
    except ValidationError as exc:
        raise format_validation_error(str(robot.root / "robot.yaml"), exc,
                                      f"controllers.{cls.name}",
                                      keys=_params_keys(cls.name)) from None
    try:
        return cls.resolved_params(robot, params)
    except ValidationError as exc:
        raise format_validation_error(source, exc, field, keys=_params_keys(cls.name)) from None


def _params_keys(controller: str) -> str:
    return f"`fallbench schema {controller}` lists its parameters"


def check_learnable_sources(cls, params, pm, source: str, field: str) -> None:
    """``store_engine`` names a simulator; ``learned_at_key`` has the key's length and
    moves values that are given (alone it would do nothing)."""
    contract = cls.learnable_for(params) if cls.learnable is not None else None
    if contract is None:
        return
    engine = getattr(params, "store_engine", None)
    known = pm.registry("simulator").names()
    if engine is not None and engine not in known:
        raise InputError.at(source, f"{field}.store_engine", (
            f"no simulator '{engine}' (known: {', '.join(known)})"))
    key = getattr(params, "learned_at_key", None)
    if key is None:
        return
    if len(key) != len(contract.key):
        raise InputError.at(source, f"{field}.learned_at_key", (
            f"{len(key)} values for the key ({', '.join(contract.key)}); give "
            f"{len(contract.key)}"))
    if not any(getattr(params, name, None) is not None for name in contract.names):
        raise InputError.at(source, f"{field}.learned_at_key", (
            f"it moves the learnable values given here to each push's key, and none is "
            f"given ({', '.join(contract.names)}); give them, or leave it out"))


def check_controller_builds(cls, robot, params: dict, source: str, field: str) -> None:
    """Build the controller once for the robot, as every episode will: a constructor
    that refuses the robot or its parameters (a joint name it does not find, a model
    file it cannot read) fails here, once, and not in every episode."""
    from fallbench.core.plugins import _one_line

    try:
        cls(robot, dict(params))
    except InputError as exc:
        raise InputError(*(f"{source}: {field}: {line}" for line in exc.lines)) from None
    except Exception as exc:  # a third party's constructor: any error, one line
        raise InputError.at(source, field, (
            f"controller '{cls.name}' cannot be built for robot '{robot.name}' "
            f"({_one_line(exc)})")) from None


def check_controller_files(cls, robot, params, engine: str, source: str, field: str) -> None:
    """The store a learnable controller will read on ``engine``: an explicit one must
    exist; any one must be a valid store (finite numbers) of this controller."""
    from fallbench.core.store import ParameterStore

    for setting in cls.store_settings(params):
        path = cls.store_file(robot, setting, engine)
        if path is None:
            continue
        if not path.is_file():
            if setting.store:
                raise InputError.at(source, f"{field}.store", (
                    f"no store file {path} (a store written by `fallbench learn`, or "
                    "leave `store` unset to use the robot's own)"))
            continue  # no store learned for this robot and engine: the initial values run
        store = ParameterStore.load(path)
        foreign = set(store.params) - set(cls.learnable_for(setting).names)
        if store.controller not in cls.compatible_stores | {cls.name} or foreign:
            raise InputError.at(source, f"{field}.store", (
                f"{path} holds parameters of controller '{store.controller}' "
                f"({', '.join(store.params)}), not of {cls.name}"))


def check_learning(scenario: Scenario, source: str, pm, robot, spec=None):
    """The ``learning:`` section (or ``spec``, the section with the command line's
    changes): a learnable controller, its fixed params merged with the robot's defaults,
    the learner and its params, the scales. Returns the spec with the controller named
    and every scale given (None if the scenario neither asks nor offers anything to
    learn)."""
    from fallbench.config.learning import LearningSpec

    spec = spec or scenario.learning or LearningSpec()
    names = [c.name for c in scenario.controller_specs()]
    field = "learning.controller"
    if spec.controller is None:
        learnable = []
        for name in dict.fromkeys(names):
            try:
                cls = pm.registry("controller").load(name)
            except (PluginError, MissingDependencyError):
                continue
            if cls.learnable is not None:
                learnable.append(name)
        if not learnable:
            if scenario.learning is None:
                return None  # nothing to learn here, and nothing asked
            raise InputError.at(source, field, (
                "no controller of this scenario declares learnable parameters; name one "
                "that does"))
        name = learnable[0]
    else:
        name = spec.controller
    try:
        cls = pm.registry("controller").load(name)
    except (PluginError, MissingDependencyError) as exc:
        raise InputError.at(source, field, str(exc)) from None
    if cls.learnable is None:
        raise InputError.at(source, field, (
            f"controller '{name}' declares no learnable parameters (Controller.learnable)"))
    check_controller_params(cls, robot, spec.controller_params, source,
                            "learning.controller_params")
    contract = cls.learnable_for(cls.resolved_params(robot, spec.controller_params))
    for field_name in ("mirror", "mirror_check"):
        if getattr(spec, field_name) and contract.offsets:
            raise InputError.at(source, f"learning.{field_name}", (
                f"{name}'s {', '.join(contract.offsets)} are offsets from the push's key, not "
                "values by function, so a mirror image cannot share them: set "
                f"{field_name}: false"))
    if spec.engine_check and len(scenario.simulators) < 2:
        raise InputError.at(source, "learning.engine_check", (
            f"it tries the other engines' values, and this run learns on "
            f"{', '.join(scenario.simulators)} alone: name two or more simulators, or set "
            "engine_check: false"))
    unknown = sorted(set(spec.scales) - set(contract.names))
    if unknown:
        raise InputError.at(source, "learning.scales", (
            f"{', '.join(unknown)}: not learnable parameters of {name} (it learns "
            f"{', '.join(contract.names)})"))
    bad = [k for k, v in spec.scales.items() if not v > 0]
    if bad:
        raise InputError.at(source, f"learning.scales.{bad[0]}", "must be a number > 0")
    try:
        learner_cls = pm.registry("learner").load(spec.learner)
    except (PluginError, MissingDependencyError) as exc:
        raise InputError.at(source, "learning.learner / --learner", str(exc)) from None
    try:
        learner_cls.Params.model_validate(spec.learner_params)
    except ValidationError as exc:
        raise format_validation_error(source, exc, "learning.learner_params / --set", keys=(
            f"`fallbench schema {spec.learner}` lists its settings")) from None
    if spec.holdout is not None:
        trained = [(m, a % 360.0) for m in scenario.push.magnitudes_N
                   for a in scenario.push.angles_deg]
        both = [(m, a) for m in spec.holdout.magnitudes_N for a in spec.holdout.angles_deg
                if any(abs(m - tm) < 1e-9 and abs(a % 360.0 - ta) < 1e-9 for tm, ta in trained)]
        if both:
            raise InputError.at(source, "learning.holdout", (
                f"{both[0][0]:g} N at {both[0][1]:g} deg is also a trained push (push:): "
                "held-out pushes are the ones the run does not train on"))
    if spec.cold is not None:  # the cold pushes' settings, on top of those
        try:
            learner_cls.Params.model_validate({**spec.learner_params,
                                               **spec.cold.learner_params})
        except ValidationError as exc:
            raise format_validation_error(source, exc, "learning.cold.learner_params", keys=(
                f"`fallbench schema {spec.learner}` lists its settings")) from None

    return spec.model_copy(update={"controller": name,
                                   "scales": {**contract.scales, **spec.scales}})
