"""The learnable-parameter contract of a controller.

A controller that can be learned declares a :class:`LearnableContract` (the class
attribute ``Controller.learnable``): the parameters (names with their units, scales,
bounds), and the *key* its learned values are looked up by at run time (the tripod's is
the push's GFPE). ``fallbench learn`` then works for it as for the tripod:

- trial 0 runs the controller at its initial values (``parameters: initial``); the
  controller reports the key and the values it used (:meth:`Controller.resolve_learnable`
  records both in ``info``);
- the learner proposes values in normalised units, ``u = (x - x0) / scale``; each trial
  runs them as explicit parameters, clipped to the bounds;
- the best values of each push go into a store (:mod:`fallbench.core.store`) under the
  push's key; at run time the controller computes the key when the fall is detected
  and looks its values up there.

The controller's ``Params`` model subclasses :class:`LearnableParams` and has one
optional float field per learnable parameter (``None``: not set by the scenario).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, Literal

from pydantic import Field

from fallbench.core.params import FILE, ControllerParams

#: ``params_source`` values besides ``store:...`` (see :meth:`Controller.resolve_learnable`)
INITIAL, EXPLICIT = "initial", "explicit"


@dataclass(frozen=True)
class Learnable:
    """One learnable parameter."""

    name: str  # the Params field, its unit in the name: "step_x_m"
    unit: str  # "m", "deg", ...
    scale: float  # one normalised learner unit, in `unit`
    description: str = ""
    lower: float = -math.inf  # bounds, in `unit`
    upper: float = math.inf
    #: blend and store this parameter as an offset from this key component (a step
    #: point that moves with the GFPE)
    offset_from: str | None = None


@dataclass(frozen=True)
class LearnableContract:
    params: tuple[Learnable, ...]
    key: tuple[str, ...]  # the lookup key's components, units in the names
    key_unit: str = ""
    key_description: str = ""

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    @property
    def scales(self) -> dict[str, float]:
        return {p.name: p.scale for p in self.params}

    @property
    def offsets(self) -> dict[str, str]:
        return {p.name: p.offset_from for p in self.params if p.offset_from}

    def clip(self, values: dict[str, float]) -> dict[str, float]:
        by = {p.name: p for p in self.params}
        return {k: min(max(v, by[k].lower), by[k].upper) for k, v in values.items()}

    def moved(self, values: dict[str, float], key_there: Sequence[float],
              key_here: Sequence[float]) -> dict[str, float]:
        """``values`` learned at ``key_there``, for ``key_here``: each offset parameter
        (the tripod's step point, from the GFPE) moved with the key, within bounds."""
        out = {k: float(v) for k, v in values.items()}
        for name, component in self.offsets.items():
            if name in out:
                i = self.key.index(component)
                out[name] += float(key_here[i]) - float(key_there[i])
        return self.clip(out)


class LearnableParams(ControllerParams):
    """Base of the ``Params`` of a controller with learnable parameters: where the values
    that the scenario does not set come from."""

    parameters: Literal["learned", "initial"] = Field(
        "learned", description="where unset learnable parameters come from: the store "
        "learned for this robot and engine (the initial values if there is none), or the "
        "controller's initial values")
    store: str | None = Field(
        None, description="a parameter store file (default: the robot's own, "
        "<robot folder>/stores/<controller>-<robot>-<engine>.json); a relative path is "
        "looked for beside the scenario file, then in the working directory",
        json_schema_extra=FILE)
    store_engine: str | None = Field(
        None, description="use the robot's store learned on this engine (sim-to-sim "
        "transfer); default: the engine the episode runs on")
    learned_at_key: list[float] | None = Field(
        None, description="the lookup key the explicitly set values were learned at: "
        "their offset parameters (the tripod's step point, from the GFPE) move from it "
        "to this episode's key, as a store's look-up moves them (default: taken as they "
        "are)")

    #: fields that choose the source of the values, not part of a store's fixed settings
    SOURCE_FIELDS: ClassVar[frozenset[str]] = frozenset(
        {"parameters", "store", "store_engine", "learned_at_key"})
