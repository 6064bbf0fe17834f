"""The ``policy`` controller: runs an exported neural-network fall policy (ONNX, through
onnxruntime) with a declared observation and action layout (docs/policies.md).

The layout (:mod:`fallbench.envs.layout`) comes from the params
(``observation_layout``, ``action_layout``, ``control_rate_Hz``, ``action_mode``,
``action_scale_rad``), else from the layout file beside the model
(``policy.onnx`` -> ``policy.layout.json``, or ``layout_path``), else the default layout
of the robot. It is checked against the robot and against the model's input and output
shapes (declared, and by one run on zeros) when the scenario is validated, so a
mismatch is one line naming the scenario, the field and the model before anything runs.

The observations come from :class:`fallbench.envs.observation.ObservationBuilder`, the
one :class:`fallbench.envs.FallEnv` uses, and the actions go through the same
:class:`~fallbench.envs.observation.ActionMap`: a policy trained in the environment runs
here identically. Until the trigger the robot holds its standing posture; the policy
acts at the trigger and then every control period, its action held in between. A
non-finite action value holds that joint's standing posture.

``model_sha256`` is filled in with the model's content hash, so an episode's cache key
changes when the model does (a retrained model reruns its episodes); give it to pin a
model: a different file is then refused.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, ValidationError
from pydantic_core import PydanticCustomError

from fallbench.core.controller import Controller, ControllerParams
from fallbench.core.params import FILE
from fallbench.envs.layout import PolicyLayout, default_layout, sidecar_path
from fallbench.envs.observation import ActionMap, ObservationBuilder
from fallbench.errors import CommandError, InputError
from fallbench.physics.kinematics import kinematics_for

#: The params that declare the layout (resolved_params fills them in).
LAYOUT_FIELDS = ("observation_layout", "action_layout", "control_rate_Hz", "action_mode",
                 "action_scale_rad")
#: Output names taken as the action when a model has several outputs.
ACTION_OUTPUTS = ("action", "actions")


class PolicyParams(ControllerParams):
    """Parameters of the policy controller (unknown keys are rejected)."""

    model_path: str | None = Field(None, description="the ONNX model (required; a relative "
                                   "path is looked for beside the scenario file, then in "
                                   "the working directory)", json_schema_extra=FILE)
    layout_path: str | None = Field(None, description="the layout file (default: "
                                    "<model>.layout.json beside the model, if there is one)",
                                    json_schema_extra=FILE)
    observation_layout: list[str] | None = Field(None, description="observation entries, in "
                                                 "order (docs/policies.md)")
    action_layout: list[str] | None = Field(None, description="the joints the model's "
                                            "outputs command, in order")
    control_rate_Hz: float | None = Field(None, gt=0, le=10_000,
                                          description="how often the policy acts (Hz)")
    action_mode: Literal["offset", "absolute"] | None = Field(
        None, description="offset: q_stand + action_scale_rad * clip(a, -1, 1); absolute: rad")
    action_scale_rad: float | None = Field(None, gt=0, le=10.0,
                                           description="offset mode: the target change of 1")
    model_sha256: str | None = Field(
        None, pattern=r"^[0-9a-f]{16}([0-9a-f]{48})?$", description="the model's content "
        "hash: the first 16 hex digits of its SHA-256, or all 64 as `sha256sum` prints "
        "them (filled in; give it to pin a model)")


#: A model whose first this many actions are all non-finite is broken.
BROKEN_TICKS = 10


class PolicyProblem(Exception):
    """A problem with a policy's files or layout: the params field and the message."""

    def __init__(self, field: str, message: str, value):
        super().__init__(message)
        self.field, self.value = field, value


def _dim(shape) -> int | None:
    last = shape[-1] if shape else None
    return last if isinstance(last, int) and last > 0 else None


class OnnxPolicy:
    """An ONNX model of one float input ``[batch, n_obs]`` (or ``[n_obs]``) and an output
    ``[batch, n_act]`` (the one named ``action``/``actions``, else the first)."""

    def __init__(self, path: Path):
        import onnxruntime as ort

        opts = ort.SessionOptions()
        opts.intra_op_num_threads = opts.inter_op_num_threads = 1
        opts.log_severity_level = 3
        try:
            self.session = ort.InferenceSession(str(path), opts,
                                                providers=["CPUExecutionProvider"])
        except Exception as exc:  # noqa: BLE001 - onnxruntime's own exception types
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise PolicyProblem("model_path", f"not a valid ONNX model ({first[:160]})",
                                str(path)) from None
        inputs, outputs = self.session.get_inputs(), self.session.get_outputs()
        if len(inputs) != 1:
            raise PolicyProblem("model_path", f"the model has {len(inputs)} inputs "
                                f"({', '.join(i.name for i in inputs)}); a policy takes one, "
                                "the observation vector", str(path))
        self.input = inputs[0]
        named = [o for o in outputs if o.name in ACTION_OUTPUTS]
        self.output = named[0] if named else outputs[0]
        self.batched = len(self.input.shape) >= 2
        self.dtype = np.float64 if self.input.type == "tensor(double)" else np.float32
        if self.input.type not in ("tensor(float)", "tensor(double)"):
            raise PolicyProblem("model_path", f"the model's input '{self.input.name}' is "
                                f"{self.input.type}; a policy takes floats", str(path))

    @property
    def n_in(self) -> int | None:
        return _dim(self.input.shape)

    @property
    def n_out(self) -> int | None:
        return _dim(self.output.shape)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, self.dtype)
        out = self.session.run([self.output.name], {self.input.name: x[None] if self.batched
                                                    else x})[0]
        return np.asarray(out, float).reshape(-1)


_CACHE: dict[tuple, tuple[OnnxPolicy, str]] = {}


def _open(path: Path) -> tuple[OnnxPolicy, str]:
    """The session and content hash of a model file (cached by path, size, mtime)."""
    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
    if key not in _CACHE:
        sha = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
        _CACHE[key] = (OnnxPolicy(path), sha)
    return _CACHE[key]


def load_policy(params: PolicyParams, robot) -> tuple[PolicyLayout, OnnxPolicy, str, str]:
    """The layout, the model, its hash and where the layout came from, all checked
    against each other and the robot; :class:`PolicyProblem` on the first problem."""
    if params.model_path is None:
        raise PolicyProblem("model_path", "the policy controller needs the ONNX model to run "
                            "(params: {model_path: policy.onnx})", None)
    path = Path(params.model_path)
    if not path.is_file():
        raise PolicyProblem("model_path", "no such ONNX file (export the policy first, e.g. "
                            "examples/train_ppo.py, or fix the path; a relative path is "
                            "looked for beside the scenario, then in the working "
                            "directory)", params.model_path)
    policy, sha = _open(path)
    if params.model_sha256 is not None and params.model_sha256[:16] != sha:
        raise PolicyProblem("model_sha256", f"{path} has hash {sha}, not the pinned one "
                            "(the model changed: update model_sha256, or remove it)",
                            params.model_sha256)
    layout_file = Path(params.layout_path) if params.layout_path else sidecar_path(path)
    base, source = None, None
    if params.layout_path or layout_file.is_file():
        try:
            base = PolicyLayout.load(layout_file)
        except InputError as exc:
            raise PolicyProblem("layout_path", exc.lines[0], str(layout_file)) from None
        source = str(layout_file)
    changes = {"observation": params.observation_layout, "action": params.action_layout,
               "control_rate_Hz": params.control_rate_Hz, "action_mode": params.action_mode,
               "action_scale_rad": params.action_scale_rad}
    changes = {k: v for k, v in changes.items() if v is not None}
    if source is None:
        source = "params" if changes else "the robot's default layout"
    elif changes:
        source = f"{source} and params"
    layout = (base.model_copy(update=changes) if base is not None
              else default_layout(robot, **changes))
    fields = {"observation": "observation_layout", "action": "action_layout"}
    problems = layout.problems(robot)
    if problems:
        where, problem = problems[0]
        name = where.partition("[")[0]
        raise PolicyProblem(fields.get(name, name), f"{problem} (layout from {source})",
                            str(path))
    n_obs, n_act = len(layout.observation), len(layout.action)
    for what, declared, n, field in (
            (f"input '{policy.input.name}'", policy.n_in, n_obs, "observation_layout"),
            (f"output '{policy.output.name}'", policy.n_out, n_act, "action_layout")):
        if declared is not None and declared != n:
            raise PolicyProblem(field, (
                f"the model's {what} has {declared} values, the layout ({source}) declares "
                f"{n}: give the layout the model was trained with"), str(path))
    try:
        out = policy(np.zeros(n_obs))
    except Exception as exc:  # noqa: BLE001 - onnxruntime's own exception types
        first = str(exc).strip().splitlines()[0][:160]
        raise PolicyProblem("observation_layout", f"the model does not run on {n_obs} "
                            f"observation values ({first})", str(path)) from None
    if out.size != n_act:
        raise PolicyProblem("action_layout", f"the model gives {out.size} action values, the "
                            f"layout ({source}) declares {n_act}", str(path))
    return layout, policy, sha, source


class Policy(Controller):
    """Run an exported policy from the trigger on (see the module docstring)."""

    name = "policy"
    Params = PolicyParams

    @classmethod
    def resolved_params(cls, robot, params=None) -> PolicyParams:
        """The validated parameters, the layout resolved and checked against the robot
        and the model (a problem is a validation error of its field), the hash filled in."""
        p = super().resolved_params(robot, params)
        try:
            layout, _, sha, _ = load_policy(p, robot)
        except PolicyProblem as exc:
            raise ValidationError.from_exception_data(cls.Params.__name__, [{
                "type": PydanticCustomError("policy", "{message}", {"message": str(exc)}),
                "loc": (exc.field,), "input": exc.value}]) from None
        return p.model_copy(update={
            "observation_layout": layout.observation, "action_layout": layout.action,
            "control_rate_Hz": layout.control_rate_Hz, "action_mode": layout.action_mode,
            "action_scale_rad": layout.action_scale_rad, "model_sha256": sha})

    def __init__(self, robot, params=None):
        super().__init__(robot, params)
        # The layout as declared (resolved_params filled in the fields it found elsewhere).
        declared = self.given_params | set(robot.controller_defaults(self.name))
        asked = self.params.model_copy(update={f: None for f in LAYOUT_FIELDS
                                               if f not in declared})
        try:
            self.layout, self.policy, sha, source = load_policy(asked, robot)
        except PolicyProblem as exc:
            raise InputError.at(self.params.model_path, exc.field, str(exc)) from None
        self.kin = kinematics_for(robot)
        self.actions = ActionMap(robot, self.layout, self.q_stand, self.kp, self.kd)
        self.builder: ObservationBuilder | None = None
        self.info.update(model=str(self.params.model_path), model_sha256=sha,
                         layout_source=source, control_rate_Hz=self.layout.control_rate_Hz)

    def reset(self, sim):
        if self.builder is None or self.builder.dt != sim.timestep_s:
            self.builder = ObservationBuilder(self.robot, self.kin, self.layout,
                                              sim.timestep_s)
        self.builder.reset()
        self.ticks = self.non_finite_ticks = 0
        self.info["control_rate_used_Hz"] = 1.0 / (self.builder.period * sim.timestep_s)
        return super().reset(sim)

    def _step_of(self, t_s: float) -> int:
        return int(round(t_s / self.builder.dt))

    def _act(self, sim, k: int):
        b = self.builder
        obs = b.observe(sim, k)
        action = self.policy(obs)
        b.set_action(action)
        self.ticks += 1
        self.info["ticks"] = self.ticks
        if not np.all(np.isfinite(action)):  # those joints hold their standing posture
            self.non_finite_ticks += 1
            self.info["non_finite_action_ticks"] = self.non_finite_ticks
            if self.non_finite_ticks == self.ticks == BROKEN_TICKS:
                raise CommandError(
                    f"its model gave non-finite actions on each of its first {BROKEN_TICKS} "
                    "ticks: a broken model (holding the posture, it would run as `none`)")
        return self.actions.command(action)

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        k = self._step_of(t_s)
        self.builder.trigger_step = k
        return self._act(sim, k)

    def command(self, t_s, sim):
        b = self.builder
        k = self._step_of(t_s)
        if b.trigger_step is None:  # before the trigger: every step, for the accelerometer
            b.sample(sim, k)
            return None
        if k > b.trigger_step and (k - b.trigger_step) % b.period == 0:
            return self._act(sim, k)
        if b.needs_sample(k):
            b.sample(sim, k)
        return None
