"""The hooks a fallbench plugin can implement.

Every hook receives a ``register`` callable and calls it once per part it provides::

    @fallbench.hookimpl
    def register_controllers(register):
        register("my_controller", "my_pkg.controller:MyController")

``register(name, factory, *, requires=(), install_hint=None, description="")``:

- ``factory`` is a class or a lazy ``"module:attribute"`` string. Lazy strings keep
  engine imports out of plugin discovery, so a missing engine never breaks the CLI.
- ``requires`` lists importable module names the part needs (``("mujoco",)``), or
  ``dist:NAME`` for a distribution that ships only data (``"dist:example-robot-data"``).
  When one is missing the part is listed as unavailable, with ``install_hint``.

``register_metrics`` takes the columns a metric fills as well
(``register(name, compute, columns=[Metric(...), ...])``). ``docs/plugins.md`` has a
tested example of every hook.
"""

from __future__ import annotations

import pluggy

from fallbench import PROJECT_NAME

hookspec = pluggy.HookspecMarker(PROJECT_NAME)


@hookspec
def register_simulators(register) -> None:
    """Register physics backends (subclasses of :class:`fallbench.core.simulator.Simulator`)."""


@hookspec
def register_robots(register) -> None:
    """Register robots: factories returning a :class:`fallbench.core.robot.Robot`."""


@hookspec
def register_controllers(register) -> None:
    """Register fall controllers (subclasses of :class:`fallbench.core.controller.Controller`)."""


@hookspec
def register_learners(register) -> None:
    """Register parameter learners (subclasses of :class:`fallbench.core.learner.Learner`)."""


@hookspec
def register_executors(register) -> None:
    """Register executors (subclasses of :class:`fallbench.core.executor.Executor`)."""


@hookspec
def register_metrics(register) -> None:
    """Register metric providers: ``register(name, compute, columns=[Metric, ...])``, where
    ``compute(episode)`` returns the columns' values for one episode
    (:class:`fallbench.metrics.context.EpisodeData`)."""


@hookspec
def register_reports(register) -> None:
    """Register reports (subclasses of :class:`fallbench.core.report.Report`)."""
