"""The conditions a parameter store was learned under, against a run's.

A store's values are the best ones for the engine, time step and settings of its
learning trials (``learned_with``, :mod:`fallbench.core.store`): the full-size robot's
PyBullet store learned with the explicit PD at 4 substeps kept, run with the implicit
PD at 1, 19 of its 21 real tripods at 0.31x of ``none`` instead of 21 at 0.22x
(docs/engines.md). :func:`store_mismatches` lists, before a run, every store it will
read whose conditions differ from the run's, so ``fallbench run`` can say so once.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from fallbench.config.scenario import Scenario
from fallbench.core.store import ParameterStore, condition_differences, learning_conditions


def run_conditions(scenario: Scenario, simulator: str, timestep_s: float, manager) -> dict:
    """``learned_with`` as trials of ``scenario`` on ``simulator`` would record it."""
    settings = manager.simulator(simulator).Settings.model_validate(
        scenario.engine.get(simulator, {}))
    return learning_conditions(timestep_s, scenario.settle_s, settings)


#: What a run is compared on; the settling time is recorded, not compared (it only says
#: how long the robot stood before the push).
COMPARED = ("timestep_s", "engine_settings")


@dataclass(frozen=True)
class Mismatch:
    store: Path
    simulator: str
    timestep_s: float
    differences: tuple[str, ...]

    def line(self) -> str:
        return (f"{self.store}: learned under other conditions than this run's on "
                f"{self.simulator} at {self.timestep_s:g} s ({'; '.join(self.differences)}): "
                "its values may not carry over (relearn with `fallbench learn`)")


def store_mismatches(scenario: Scenario, manager, robot) -> list[Mismatch]:
    """Every store the scenario's controllers read whose ``learned_with`` differs from
    the run's conditions (:data:`COMPARED`). A store learned on another engine
    (sim-to-sim transfer) is compared on the time step only; a store that records no
    conditions is not compared."""
    found: dict[tuple, Mismatch] = {}
    conditions = {(sim, dt): run_conditions(scenario, sim, dt, manager)
                  for sim in scenario.simulators for dt in scenario.timesteps_s}
    for spec in scenario.controller_specs():
        cls = manager.controller(spec.name)
        params = cls.resolved_params(robot, spec.params)
        for (sim, dt), now in conditions.items():
            for setting in cls.store_settings(params):
                path = cls.store_file(robot, setting, sim)
                if path is None or not Path(path).is_file():
                    continue
                store = ParameterStore.load_cached(path)
                compared = COMPARED if store.engine == sim else ("timestep_s",)
                then, here = ({k: v for k, v in d.items() if k in compared}
                              for d in (store.learned_with or {}, now))
                diffs = condition_differences(then, here)
                if diffs:
                    key = (str(path), sim, dt)
                    found.setdefault(key, Mismatch(Path(path), sim, dt, tuple(diffs)))
    return list(found.values())
