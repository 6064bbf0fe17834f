"""PyBullet backend for fallbench (``pip install 'fallbench[pybullet]'``).

Importing this module never imports pybullet: the simulator is registered lazily.
"""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_simulators(register) -> None:
    register(
        "pybullet",
        "fallbench_pybullet.simulator:PybulletSimulator",
        requires=("pybullet",),
        install_hint="pip install 'fallbench[pybullet]'",
        description="PyBullet (rigid contacts, DIRECT mode)",
    )
