"""The built-in reports, registered through the ``fallbench`` entry points like any
plugin's reports (``fallbench plugins`` lists them)."""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_reports(register) -> None:
    register("engines", "fallbench.report.compare:EnginesReport",
             description="the same episodes on each engine: spread and verdict per metric")
    register("timestep", "fallbench.report.compare:TimestepReport",
             description="each metric against the time step, and whether it converges")
    register("strategies", "fallbench.report.strategies:StrategiesReport",
             description="each controller against the baseline; landings as intended")
    register("directions", "fallbench.report.directions:DirectionsReport",
             description="each controller against the baseline in every push direction")
    register("table1", "fallbench.report.table1:Table1Report",
             description="the paper's Table I: baseline, initial and learned values")
    register("transfer", "fallbench.report.table1:TransferReport",
             description="values learned on one engine, run on every engine")
    register("trunk", "fallbench.report.trunk:TrunkReport",
             description="trunk IMU acceleration per controller (off by default)")
    register("single_push", "fallbench.report.single_push:SinglePushReport",
             description="forces, energies, filmstrip and peaks of a single push")
    register("learning", "fallbench.report.learning:LearningReport",
             description="per push: cost before and after, trials to 5 %, curves")
    register("learners", "fallbench.report.learning:LearnersReport",
             description="every learning run of a folder side by side")
