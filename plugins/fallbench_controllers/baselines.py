"""Baselines: no fall control, and a limp robot."""

from __future__ import annotations

import numpy as np

from fallbench.controller import Controller
from fallbench.simulator import JointCommand


class NoControl(Controller):
    """The paper's "without fall control": hold the standing posture throughout."""

    name = "none"

    def command(self, t_s, sim):
        return None


class Limp(Controller):
    """Stand with the robot's PD gains, then apply zero joint torque from the trigger on."""

    name = "limp"

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        zeros = np.zeros(len(self.q_stand))
        return JointCommand(self.q_stand.copy(), zeros, zeros.copy())

    def command(self, t_s, sim):
        return None
