"""The Ray executor: each task is a Ray core task (``ray.remote``), on a local Ray or a
cluster (``address``: ``auto``, ``ray://host:10001``, or None for a local instance).

Tasks run with Ray's own retries off (``max_retries=0``): a task whose worker or node
died comes back as :class:`WorkerDied`, and the dispatcher reruns it once, as with the
local executor. The driver (the CLI) receives
every result and is the only one to write files.
"""

from __future__ import annotations

import os
import socket

import ray
from ray.exceptions import NodeDiedError, WorkerCrashedError

from fallbench.core.executor import Executor, WorkerDied
from fallbench.errors import InputError

#: How long to wait for a cluster's head to answer before giving up (s).
CONNECT_TIMEOUT_S = 10.0


def _reachable(address: str) -> None:
    """A ``host:port`` (or ``ray://host:port``) address must answer: Ray itself retries
    an unreachable one for minutes."""
    target = address.removeprefix("ray://")
    host, sep, port = target.rpartition(":")
    if address == "auto" or not sep or not port.isdigit():
        return
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise InputError.at("command line", "--address", (
            f"nothing answers at {target} ({exc.strerror or exc}): start the head with "
            "`ray start --head`, and give its address as `ray start` prints it")) from None


class RayExecutor(Executor):
    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None, **options):
        super().__init__(workers, **options)
        self._owns = not ray.is_initialized()
        if self._owns:
            if address:
                _reachable(address)
            kwargs = {"address": address} if address else {"num_cpus": workers or os.cpu_count()}
            try:
                ray.init(**kwargs, include_dashboard=False, log_to_driver=False,
                         ignore_reinit_error=True)
            except ConnectionError as exc:  # `auto` with no cluster on this machine
                raise InputError.at("command line", "--address", (
                    f"no Ray cluster at '{address}' ({str(exc).split('.')[0]}): start one "
                    "with `ray start --head`, or leave --address out for a local Ray")) from None
        self._remote = {}
        self._refs: dict = {}
        self._next = 0

    def submit(self, fn, arg) -> int:
        if fn not in self._remote:
            self._remote[fn] = ray.remote(max_retries=0, num_cpus=1)(fn)
        ticket, self._next = self._next, self._next + 1
        self._refs[self._remote[fn].remote(arg)] = ticket
        return ticket

    def wait(self):
        done, _ = ray.wait(list(self._refs), num_returns=1)
        ref = done[0]
        ticket = self._refs.pop(ref)
        try:
            return ticket, True, ray.get(ref)
        except (WorkerCrashedError, NodeDiedError) as exc:
            return ticket, False, WorkerDied(str(exc).splitlines()[0])
        except ray.exceptions.RayTaskError as exc:
            cause = exc.cause if getattr(exc, "cause", None) is not None else exc
            return ticket, False, cause

    def pending(self) -> int:
        return len(self._refs)

    def close(self) -> None:
        if self._owns and ray.is_initialized():
            ray.shutdown()
