"""Silence what the pybullet C extension prints straight to file descriptors 1 and 2
(its build-time banner, on import and on every connect)."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import sys

try:
    _libc = ctypes.CDLL(ctypes.util.find_library("c") or None)
except OSError:  # pragma: no cover - no C library to flush
    _libc = None


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    if _libc is not None:
        _libc.fflush(None)  # C stdio may buffer what the extension printed


@contextlib.contextmanager
def quiet_stdout():
    """Send the process's fds 1 and 2 to /dev/null for the duration."""
    fds = []
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(AttributeError, OSError, ValueError):
            fds.append(stream.fileno())
    _flush()
    saved = [os.dup(fd) for fd in fds]
    try:
        with open(os.devnull, "w") as devnull:
            for fd in fds:
                os.dup2(devnull.fileno(), fd)
            yield
    finally:
        _flush()
        for fd, copy in zip(fds, saved):
            os.dup2(copy, fd)
            os.close(copy)
