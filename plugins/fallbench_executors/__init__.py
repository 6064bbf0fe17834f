"""Built-in executors: ``local`` (a process pool) and ``ray`` (Ray core tasks)."""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_executors(register) -> None:
    register("local", "fallbench_executors.local:LocalExecutor",
             description="a process pool on this machine, one worker per core (1: in-process)")
    register("ray", "fallbench_executors.ray_executor:RayExecutor", requires=("ray",),
             install_hint="pip install 'fallbench[ray]'",
             description="Ray core tasks, on a local Ray or a cluster (--address)")
