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
