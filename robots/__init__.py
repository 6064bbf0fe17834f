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


def g1() -> Robot:
    """The Unitree G1 (29 dof, 33.3 kg), from the example-robot-data package."""
    return Robot.from_yaml(HERE / "g1" / "robot.yaml")


def talos() -> Robot:
    """PAL Talos, the reduced model (32 dof, 90.3 kg), from the example-robot-data package."""
    return Robot.from_yaml(HERE / "talos" / "robot.yaml")


@fallbench.hookimpl
def register_robots(register) -> None:
    register("fullsize", fullsize, description="1.3 m, 55 kg full-size humanoid (20 dof)")
    register("nao", nao, description="0.57 m, 5.2 kg Aldebaran NAO H25 V4.0 (24 dof)")
    outside = {"requires": ("dist:example-robot-data",),
               "install_hint": "pip install 'fallbench[robots]'"}
    register("g1", g1, description="1.32 m, 33.3 kg Unitree G1 (29 dof), example-robot-data",
             **outside)
    register("talos", talos, description="1.69 m, 90.3 kg PAL Talos (32 dof), "
             "example-robot-data", **outside)
