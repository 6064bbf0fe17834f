"""The fall-controller interface. Controllers talk only to core interfaces."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict

from fallbench.core.robot import Robot
from fallbench.core.simulator import JointCommand, Simulator


class ControllerParams(BaseModel):
    """Base of every controller's parameter model (unknown keys are rejected)."""

    model_config = ConfigDict(extra="forbid")


class Controller(ABC):
    """A fall controller.

    The runner calls :meth:`reset` once after the simulator is reset, :meth:`trigger`
    once when the fall is detected (by default when the push ends, as in the paper),
    and :meth:`command` every step. ``command`` returns a :class:`JointCommand`, or
    ``None`` to keep the last one.
    """

    name: ClassVar[str] = "?"
    Params: ClassVar[type[ControllerParams]] = ControllerParams
    #: True if :meth:`command` always returns None (the command only changes at reset
    #: and trigger): the runner may then step the stretches between events in bulk.
    open_loop: ClassVar[bool] = False

    def __init__(self, robot: Robot, params: ControllerParams | dict | None = None):
        self.robot = robot
        if params is None or isinstance(params, dict):
            #: The parameters the caller (the scenario) set, not the robot's defaults.
            self.given_params = frozenset(params or {})
            # The robot's defaults (robot.yaml `controllers: {<name>: ...}`), then the
            # scenario's params on top.
            params = self.Params.model_validate({**robot.controller_defaults(self.name),
                                                 **(params or {})})
        else:
            self.given_params = frozenset(params.model_fields_set)
        self.params = params
        self.triggered_at_s: float | None = None
        #: What the controller decided (e.g. its step point), stored with the episode.
        self.info: dict = {}
        joints = robot.joint_names
        self.kp = np.array([robot.gains(j).kp_Nm_per_rad for j in joints])
        self.kd = np.array([robot.gains(j).kd_Nms_per_rad for j in joints])
        posture = robot.standing_posture()
        self.q_stand = np.array([posture[j] for j in joints])

    def standing_command(self) -> JointCommand:
        """Hold the standing posture with the robot's own PD gains."""
        return JointCommand(self.q_stand.copy(), self.kp.copy(), self.kd.copy())

    def reset(self, sim: Simulator) -> JointCommand | None:
        """Start of an episode (the robot stands). Default: hold the standing posture."""
        self.triggered_at_s = None
        return self.standing_command()

    def trigger(self, t_s: float, sim: Simulator) -> JointCommand | None:
        """The fall has been detected at ``t_s``."""
        self.triggered_at_s = t_s
        return None

    @property
    def holding(self) -> bool:
        """True while :meth:`command` returns None, without reading the simulator, until
        the next :meth:`trigger`: the runner may then step in bulk (MuJoCo: ``rollout``).
        Open-loop controllers always hold; a closed-loop one may hold in some phases."""
        return self.open_loop

    @abstractmethod
    def command(self, t_s: float, sim: Simulator) -> JointCommand | None:
        """Called every step; ``None`` keeps the previous command."""
