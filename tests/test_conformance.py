"""Every registered simulator passes the conformance suite with every registered robot."""

from __future__ import annotations

import pytest

from fallbench.core.plugins import PluginManager
from fallbench.testing import check_simulator

MANAGER = PluginManager()
SIMULATORS = MANAGER.registry("simulator").names()
ROBOTS = MANAGER.registry("robot").names()


@pytest.mark.parametrize("robot_name", ROBOTS)
@pytest.mark.parametrize("sim_name", SIMULATORS)
def test_simulator_conformance(sim_name, robot_name):
    entry = MANAGER.registry("simulator").get(sim_name)
    if not entry.available:
        pytest.skip(f"{sim_name}: {entry.install_hint}")
    robot = MANAGER.robot(robot_name)()
    checks = check_simulator(entry.load(), robot)
    failed = [c for c in checks if not c.passed]
    assert not failed, "\n".join(map(str, checks))


def test_a_broken_backend_fails_the_suite(robot):
    """The suite can fail: a backend that reports half the contact force is caught."""
    from fallbench_mujoco.simulator import MujocoSimulator

    class HalfForce(MujocoSimulator):
        def contact_normal_forces(self):
            return 0.5 * super().contact_normal_forces()

    failed = {c.name for c in check_simulator(HalfForce, robot) if not c.passed}
    assert {"support_force", "drop_impulse"} <= failed


@pytest.mark.parametrize("sim_name", SIMULATORS)
def test_torque_command(sim_name, robot):
    """JointCommand(kp=0, kd=0, tau_ff) is a pure torque command clipped to the effort, on
    every engine (the suite's torque_command check alone: a fast one)."""
    from fallbench.testing import check_torque_command

    entry = MANAGER.registry("simulator").get(sim_name)
    if not entry.available:
        pytest.skip(f"{sim_name}: {entry.install_hint}")
    check = check_torque_command(entry.load()(robot, 0.001), robot)
    assert check.passed, str(check)


def test_the_torque_check_can_fail(robot):
    """A backend that applies the feedforward outside the effort clamp (as MuJoCo's
    qfrc_applied would), or not at all, fails the torque_command check."""
    from fallbench.testing import check_torque_command
    from fallbench_mujoco.simulator import MujocoSimulator

    class Unclipped(MujocoSimulator):
        def _apply(self, command):
            super()._apply(command)
            self.model.actuator_biasprm[:, 0] = 0.0
            if command.tau_ff_Nm is not None:
                self.data.qfrc_applied[self._vadr] = command.tau_ff_Nm

    class Ignored(MujocoSimulator):
        def _apply(self, command):
            super()._apply(command)
            self.model.actuator_biasprm[:, 0] = 0.0

    for cls in (Unclipped, Ignored):
        check = check_torque_command(cls(robot, 0.001), robot)
        assert not check.passed, str(check)
