"""Built-in robot descriptions, registered through the ``fallbench`` entry points.

Each robot lives in its own folder (``robots/<name>/``) with a URDF and a
``robot.yaml``; robots are data, with no engine code.
"""

from __future__ import annotations

from pathlib import Path

import fallbench
from fallbench.core.robot import Robot

HERE = Path(__file__).resolve().parent


def fullsize() -> Robot:
    """The 1.3 m, 55 kg full-size humanoid of the Tripod Fall paper's simulations."""
    return Robot.from_yaml(HERE / "fullsize" / "robot.yaml")


def nao() -> Robot:
    """The Aldebaran NAO H25 (V4.0): 0.57 m, 5.2 kg, 24 joints."""
    return Robot.from_yaml(HERE / "nao" / "robot.yaml")


@fallbench.hookimpl
def register_robots(register) -> None:
    register("fullsize", fullsize, description="1.3 m, 55 kg full-size humanoid (20 dof)")
    register("nao", nao, description="0.57 m, 5.2 kg Aldebaran NAO H25 V4.0 (24 dof)")
