"""The local executor: a process pool (``spawn``), or the calling process for 1 worker."""

from __future__ import annotations

import multiprocessing as mp
import os
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor
from concurrent.futures import wait as wait_futures
from concurrent.futures.process import BrokenProcessPool

from fallbench.executor import Executor, WorkerDied


class LocalExecutor(Executor):
    name = "local"

    def __init__(self, workers: int | None = None, **options):
        super().__init__(workers or os.cpu_count() or 1, **options)
        self._pool: ProcessPoolExecutor | None = None
        self._futures: dict[Future, int] = {}
        self._inline: list[tuple] = []
        self._next = 0

    def _ensure_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                             mp_context=mp.get_context("spawn"))
        return self._pool

    def submit(self, fn, arg) -> int:
        ticket, self._next = self._next, self._next + 1
        if self.workers <= 1:  # in this process, in submission order, run by wait()
            self._inline.append((ticket, fn, arg))
            return ticket
        try:
            future = self._ensure_pool().submit(fn, arg)
        except BrokenProcessPool:
            self._restart()
            future = self._ensure_pool().submit(fn, arg)
        self._futures[future] = ticket
        return ticket

    def _restart(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = None

    def wait(self):
        if self._inline:
            ticket, fn, arg = self._inline.pop(0)
            try:
                return ticket, True, fn(arg)
            except Exception as exc:  # noqa: BLE001 - reported to the caller
                return ticket, False, exc
        done, _ = wait_futures(list(self._futures), return_when=FIRST_COMPLETED)
        future = min(done, key=lambda f: self._futures[f])
        ticket = self._futures.pop(future)
        exc = future.exception()
        if isinstance(exc, BrokenProcessPool):
            # A worker died: the pool is unusable, and every task on it is lost. Start a
            # new pool; the dispatcher resubmits the lost tasks.
            self._restart()
            return ticket, False, WorkerDied(str(exc) or "a worker process died")
        if exc is not None:
            return ticket, False, exc
        return ticket, True, future.result()

    def pending(self) -> int:
        return len(self._futures) + len(self._inline)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
