"""One writer per results folder: an advisory lock held while a command writes it.

``fallbench run`` locks its results folder, ``fallbench learn`` its learning folder
(``learn_<learner>/``), for as long as they write. A second command on the same folder
exits with code 2 and one line naming the holder (its process, host, command and start
time). The lock is an ``flock`` on ``.fallbench.lock`` in the folder: the kernel drops
it when the holder exits, however it exits (``kill -9`` included), so a lock never goes
stale; the holder's details in the file are only for the message.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import sys
import time
from pathlib import Path

from fallbench.errors import InputError

LOCK_NAME = ".fallbench.lock"


class FolderLock:
    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self._fd: int | None = None

    def acquire(self) -> FolderLock:
        self.folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_holder(fd)
            os.close(fd)
            raise InputError.at(str(self.folder), "-", (
                f"in use by {holder}; wait for it to finish, stop it, or choose another "
                "folder with --out")) from None
        info = {"pid": os.getpid(), "host": socket.gethostname(),
                "command": " ".join(["fallbench", *sys.argv[1:]]),
                "since": time.strftime("%Y-%m-%d %H:%M:%S")}
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(info).encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def _read_holder(fd: int) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0) or b"{}")
        return (f"process {info['pid']} on {info['host']} (`{info['command']}`, since "
                f"{info['since']})")
    except (ValueError, KeyError, TypeError, OSError):
        return "another fallbench process"
