"""Where ``package://NAME/...`` URIs point: ROS-style packages on this machine.

A URDF written for ROS names its meshes ``package://NAME/path``. fallbench resolves
``NAME`` in, in order:

1. the folders a robot names itself (``package_paths`` in its ``robot.yaml``, relative
   to that file): each is a package folder (named ``NAME``) or a folder of packages;
2. ``ROS_PACKAGE_PATH`` (folders of packages, ``:``-separated) and
   ``AMENT_PREFIX_PATH`` (prefixes whose ``share/`` holds packages);
3. the share folders of installed Python distributions: ``<site>/cmeel.prefix/share``
   (``example-robot-data``, pinocchio's ``cmeel`` packages) and ``<site>/share``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from pathlib import Path


def package_roots(extra: Iterable[str | Path] = ()) -> list[Path]:
    """Folders that hold packages (or are one), in lookup order (see the module)."""
    roots: list[Path] = [Path(p) for p in extra]
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if entry:
            roots.append(Path(entry))
    for entry in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if entry:
            roots.append(Path(entry) / "share")
    for entry in sys.path:
        if entry:
            roots += [Path(entry) / "cmeel.prefix" / "share", Path(entry) / "share"]
    seen, out = set(), []
    for root in roots:
        key = str(root)
        if key not in seen and root.is_dir():
            seen.add(key)
            out.append(root)
    return out


def find_package(name: str, roots: Iterable[Path]) -> Path | None:
    """The folder of package ``name`` (a root named ``name``, or ``root/name``)."""
    for root in roots:
        if root.name == name:
            return root
        if (root / name).is_dir():
            return root / name
    return None


def resolve_uri(uri: str, base: Path, roots: Iterable[Path]) -> Path | None:
    """The file a URDF ``filename`` means: ``package://NAME/rel``, ``file://path``, an
    absolute path, or a path relative to the URDF's folder ``base``. None if it names a
    package that is not installed."""
    if uri.startswith("package://"):
        name, _, rel = uri[len("package://"):].partition("/")
        folder = find_package(name, roots)
        return folder / rel if folder is not None else None
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    path = Path(uri)
    return path if path.is_absolute() else base / path
