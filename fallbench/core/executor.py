"""Executors: where episodes and learning trials run (a plugin kind, like simulators).

An executor runs *tasks* (a top-level function and its picklable argument) somewhere
else, a worker process or a cluster node, and hands back their results as they finish.
Only the process that drives it (the CLI) writes results, so a worker can die
without corrupting anything: :class:`Dispatcher` retries a task whose worker died once,
and reports it as failed if it dies again.

Built-ins (``plugins/fallbench_executors``): ``local``, a process pool with one worker per
core, and ``ray``, Ray core tasks for a cluster (``pip install fallbench[ray]``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, ClassVar

MAX_RETRIES = 1  # a task whose worker died runs once more


class WorkerDied(Exception):
    """The worker running a task died (killed, out of memory, node lost)."""


class Executor(ABC):
    """Runs ``fn(arg)`` tasks; ``wait()`` returns ``(ticket, ok, value)`` as they finish.

    ``ok`` is False when the task raised (``value`` is then the exception); a dead
    worker is reported as a :class:`WorkerDied` exception.
    """

    name: ClassVar[str] = "?"

    def __init__(self, workers: int | None = None, **options: Any):
        self.workers = workers
        self.options = options

    @abstractmethod
    def submit(self, fn: Callable[[Any], Any], arg: Any) -> int:
        """Start a task; return its ticket."""

    @abstractmethod
    def wait(self) -> tuple[int, bool, Any]:
        """Block until a submitted task finishes."""

    @abstractmethod
    def pending(self) -> int:
        """Tasks submitted and not yet returned by ``wait``."""

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release the workers."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@dataclass
class _Task:
    fn: Callable[[Any], Any]
    arg: Any
    key: Any
    tries: int = 0


class Dispatcher:
    """Submits keyed tasks to an executor, retries dead workers once, yields results.

    ``results()`` yields ``(key, ok, value)``; the caller may ``submit`` more tasks while
    iterating (learning submits a job's next trial when its last one returns).
    """

    def __init__(self, executor: Executor, retries: int = MAX_RETRIES):
        self.executor = executor
        self.retries = retries
        self._tasks: dict[int, _Task] = {}
        self.retried: list[Any] = []

    def submit(self, fn: Callable[[Any], Any], arg: Any, key: Any) -> None:
        self._start(_Task(fn, arg, key))

    def _start(self, task: _Task) -> None:
        self._tasks[self.executor.submit(task.fn, task.arg)] = task

    def results(self) -> Iterator[tuple[Any, bool, Any]]:
        while self._tasks:
            ticket, ok, value = self.executor.wait()
            task = self._tasks.pop(ticket)
            if not ok and isinstance(value, WorkerDied) and task.tries < self.retries:
                task.tries += 1
                self.retried.append(task.key)
                self._start(task)
                continue
            yield task.key, ok, value


def map_tasks(executor: Executor, fn: Callable[[Any], Any], items: list[tuple[Any, Any]]
              ) -> Iterator[tuple[Any, bool, Any]]:
    """Run ``fn(arg)`` for every ``(key, arg)``; yield ``(key, ok, value)`` as they finish."""
    dispatcher = Dispatcher(executor)
    for key, arg in items:
        dispatcher.submit(fn, arg, key)
    yield from dispatcher.results()


def get_executor(name: str, workers: int | None = None, **options: Any) -> Executor:
    from fallbench.core.plugins import get_plugin_manager

    return get_plugin_manager().executor(name)(workers, **options)
