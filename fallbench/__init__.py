"""fallbench: benchmark humanoid falls and fall controllers across physics engines."""

from __future__ import annotations

import pluggy

__version__ = "0.1.0"

PROJECT_NAME = "fallbench"

#: Marker for hook implementations: ``@fallbench.hookimpl``.
hookimpl = pluggy.HookimplMarker(PROJECT_NAME)

__all__ = ["__version__", "hookimpl", "PROJECT_NAME"]
