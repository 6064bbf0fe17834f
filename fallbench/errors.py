"""Exceptions with a stable meaning for the CLI's exit codes.

``InputError`` (exit code 2) is bad user input: a scenario file, a plugin name, a
missing engine package. Its message is a single ``FILE: FIELD: problem`` line.
``DivergenceError`` is a simulation that blew up; the runner records the episode as
``diverged`` and carries on.
"""

from __future__ import annotations


class FallbenchError(Exception):
    """Base class of every error fallbench raises on purpose."""


class InputError(FallbenchError):
    """Bad input. ``lines`` holds one ``FILE: FIELD: problem`` line per problem."""

    def __init__(self, *lines: str):
        self.lines = [line for line in lines if line]
        super().__init__("\n".join(self.lines))

    @classmethod
    def at(cls, source: str, field: str, problem: str) -> InputError:
        return cls(f"{source}: {field}: {problem}")


class NotARobotFile(InputError):
    """A file given as a robot.yaml that is a scenario."""


class PluginError(InputError):
    """An unknown, duplicate or unusable plugin."""


class MissingDependencyError(PluginError):
    """A plugin whose engine package is not installed."""


class DivergenceError(FallbenchError):
    """The simulated state became non-finite or exploded."""

    def __init__(self, message: str, time_s: float | None = None):
        self.time_s, self.reason = time_s, message
        super().__init__(message if time_s is None else f"{message} at t={time_s:.4f} s")


class CommandError(FallbenchError, ValueError):
    """A joint command that is not one (a wrong type, a wrong size, negative gains): the
    controller's fault, recorded as the episode's ``error``."""


class NonFiniteCommandError(DivergenceError):
    """A joint command with a NaN or an infinity: the controller's fault where the state
    it read was finite (the runner then records an ``error``), else a divergence."""
