"""DART backend for fallbench (``pip install 'fallbench[dart]'``).

Importing this module never imports dartpy: the simulator is registered lazily.
"""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_simulators(register) -> None:
    register(
        "dart",
        "fallbench_dart.simulator:DartSimulator",
        requires=("dartpy",),
        install_hint="pip install 'fallbench[dart]'",
        description="DART (dartpy; rigid LCP contacts)",
    )
