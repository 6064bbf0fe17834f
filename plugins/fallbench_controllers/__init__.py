"""Built-in baseline controllers, registered like any third-party plugin."""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_controllers(register) -> None:
    register("none", "fallbench_controllers.baselines:NoControl",
             description="hold the standing posture with the robot's PD gains (no fall control)")
    register("limp", "fallbench_controllers.baselines:Limp",
             description="zero joint torque from the trigger on")
    register("knee", "fallbench_controllers.baselines:KneeFall",
             description="safe knee landing (Fujiwara et al. 2004): knees first, arms forward")
    register("tripod", "fallbench_controllers.tripod:Tripod", requires=("placo",),
             install_hint="pip install placo==0.10.2 pin==3.8.0",
             description="step, stretch both arms, land on two hands (Yun & Goswami)")
    register("directional", "fallbench_controllers.directional:Directional",
             requires=("placo",), install_hint="pip install placo==0.10.2 pin==3.8.0",
             description="the landing by fall direction: tripod forward, hand and forearm "
             "sideways, sit-down backward")
    register("momentum", "fallbench_controllers.momentum:Momentum",
             requires=("proxsuite",), install_hint="pip install proxsuite",
             description="momentum-based whole-body control: balance, reactive step, tripod "
             "(Lee & Goswami 2010; Yun & Goswami 2011)")
    register("policy", "fallbench_controllers.policy:Policy", requires=("onnxruntime",),
             install_hint="pip install 'fallbench[policy]'",
             description="run an exported fall policy (ONNX) with a declared layout")


@fallbench.hookimpl
def register_reports(register) -> None:
    register("tripod_steps", "fallbench_controllers.tripod_report:TripodStepsReport",
             description="the tripod's steps tried and learned, and its shoulder angles")
    register("momentum", "fallbench_controllers.momentum_report:MomentumReport",
             description="the momentum controller: outcome against push per regime (Fig. 3), "
             "auto's checks, joint torques, the Gamma11 trade-off")
