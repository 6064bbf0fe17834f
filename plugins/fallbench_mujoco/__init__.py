"""MuJoCo backend for fallbench (``pip install 'fallbench[mujoco]'``).

Importing this module never imports mujoco: the simulator is registered lazily.
"""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_simulators(register) -> None:
    register(
        "mujoco",
        "fallbench_mujoco.simulator:MujocoSimulator",
        requires=("mujoco",),
        install_hint="pip install 'fallbench[mujoco]'",
        description="MuJoCo (soft contacts, URDF loaded through MjSpec)",
    )
