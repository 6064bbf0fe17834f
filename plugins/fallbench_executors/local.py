"""The local executor: one worker process per core, one task at a time each.

Each worker is a ``spawn``-started process fed through its own pipe, so the executor
always knows which task a worker holds: when a worker dies (killed, out of memory),
exactly that task is reported lost (:class:`~fallbench.core.executor.WorkerDied`) and the
worker is replaced; the other workers carry on. With one worker, tasks run in the
calling process, in order, when ``wait()`` asks for them.

While more tasks are queued than there are workers, each worker holds one task in
reserve in its pipe (:data:`PREFETCH`), so it starts the next task the moment it sends
a result instead of waiting for the driver to read it. The last tasks go only to idle
workers, so none queues behind a long one at the end. A worker that dies loses the task
it was running; its reserve goes back to the front of the queue untried.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import signal
import threading
from collections import deque
from multiprocessing.connection import wait as wait_ready

from fallbench.core.executor import Executor, WorkerDied

PREFETCH = 1  # tasks a busy worker holds in reserve while the queue is long


def _exit_reason(code: int | None) -> str:
    """A dead worker's exit code in words: a negative one is the signal that killed it
    (SIGABRT: native code aborted, its message is printed above; SIGKILL: e.g. out of
    memory)."""
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _serve(conn) -> None:
    """A worker's loop: receive ``(ticket, fn, arg)``, send ``(ticket, ok, value)``.

    A reader thread drains the pipe into a local queue, so the driver's sends (a
    reserve task) never block on a worker busy sending its own result back.
    """
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    stopping = threading.Event()  # told to stop (or the driver is gone): skip the reserve

    def read() -> None:
        while True:
            try:
                message = conn.recv()
            except (EOFError, OSError):
                message = None
            if message is None:
                stopping.set()
            inbox.put(message)
            if message is None:
                return

    threading.Thread(target=read, daemon=True).start()
    while (message := inbox.get()) is not None and not stopping.is_set():
        ticket, fn, arg = message
        try:
            reply = (ticket, True, fn(arg))
        except BaseException as exc:  # noqa: BLE001 - every failure goes back to the driver
            reply = (ticket, False, exc)
        try:
            conn.send(reply)
        except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable result
            conn.send((ticket, False, RuntimeError(f"cannot send the result back: {exc}")))


class _Worker:
    def __init__(self, ctx):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child,), daemon=True)
        self.process.start()
        child.close()
        self.tickets: deque = deque()  # (ticket, fn, arg) sent, oldest (running) first

    def stop(self, wait: bool) -> None:
        try:
            self.conn.send(None)
        except OSError:
            pass
        if wait:
            self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(timeout=5)
        self.conn.close()


class LocalExecutor(Executor):
    name = "local"

    def __init__(self, workers: int | None = None, **options):
        super().__init__(workers or os.cpu_count() or 1, **options)
        self._ctx = mp.get_context("spawn")
        self._queue: deque = deque()
        self._workers: list[_Worker] = []
        self._next = 0

    def submit(self, fn, arg) -> int:
        ticket, self._next = self._next, self._next + 1
        self._queue.append((ticket, fn, arg))
        return ticket

    def pending(self) -> int:
        return len(self._queue) + sum(len(w.tickets) for w in self._workers)

    def _send(self, worker: _Worker) -> None:
        task = self._queue.popleft()
        worker.tickets.append(task)
        try:
            worker.conn.send(task)
        except OSError:  # the worker just died: wait() finds it dead and requeues its tasks
            pass

    def _feed(self) -> None:
        while self._queue:  # idle workers first, starting new ones up to the limit
            idle = next((w for w in self._workers if not w.tickets), None)
            if idle is None and len(self._workers) < self.workers:
                idle = _Worker(self._ctx)
                self._workers.append(idle)
            if idle is None:
                break
            self._send(idle)
        for worker in self._workers:  # then a reserve for each, while the queue is long
            while len(self._queue) > self.workers and len(worker.tickets) <= PREFETCH:
                self._send(worker)

    def wait(self):
        if self.workers <= 1:
            ticket, fn, arg = self._queue.popleft()
            try:
                return ticket, True, fn(arg)
            except Exception as exc:  # noqa: BLE001 - reported to the caller
                return ticket, False, exc
        self._feed()
        busy = [w for w in self._workers if w.tickets]
        if not busy:
            raise RuntimeError("wait() with no task submitted")
        ready = wait_ready([w.conn for w in busy] + [w.process.sentinel for w in busy])
        for worker in busy:
            if worker.conn in ready or worker.process.sentinel in ready:
                break
        try:
            reply = worker.conn.recv()
        except (EOFError, OSError):
            reply = None
        if reply is None:  # the process died running its oldest task: replace it
            code = worker.process.exitcode
            self._workers.remove(worker)
            worker.stop(wait=False)
            ticket = worker.tickets.popleft()[0]
            self._queue.extendleft(reversed(worker.tickets))  # the reserve, untried
            return ticket, False, WorkerDied(f"worker process died ({_exit_reason(code)})")
        worker.tickets.popleft()
        return reply

    def close(self) -> None:
        for worker in self._workers:
            worker.stop(wait=True)
        self._workers = []
        self._queue.clear()
