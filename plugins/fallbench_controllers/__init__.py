"""Built-in baseline controllers, registered like any third-party plugin."""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_controllers(register) -> None:
    register("none", "fallbench_controllers.baselines:NoControl",
             description="hold the standing posture with the robot's PD gains (no fall control)")
    register("limp", "fallbench_controllers.baselines:Limp",
             description="zero joint torque from the trigger on")
