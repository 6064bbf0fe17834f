"""Shared fixtures. Tests use the real plugins unless they install their own manager."""

from __future__ import annotations

import pytest

from fallbench.core.plugins import reset_plugin_manager


@pytest.fixture
def fresh_plugins():
    """Reset the process-wide plugin manager before and after a test."""
    reset_plugin_manager(None)
    yield
    reset_plugin_manager(None)


@pytest.fixture(scope="session")
def robot():
    from fallbench_robots import fullsize

    return fullsize()


@pytest.fixture(scope="session")
def kin(robot):
    from fallbench.physics.kinematics import Kinematics

    return Kinematics(robot)
