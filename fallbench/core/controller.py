"""The fall-controller interface. Controllers talk only to core interfaces.

A controller

- commands the joints (:meth:`Controller.command`, a :class:`JointCommand` every step);
- may declare what it means to land on (:meth:`Controller.intent`, a
  :class:`~fallbench.core.intent.LandingIntent`): every report checks the episode
  against it, and a controller that declares nothing is reported ``unchecked``;
- may declare learnable parameters (:attr:`Controller.learnable`, see
  :mod:`fallbench.core.learnable`): ``fallbench learn`` then learns them per push;
- says where its parameters came from (:attr:`Controller.params_source`: ``initial``,
  ``explicit`` or ``store:<file>#<entry ids, comma-separated>@<engine>/<robot>``),
  written to every row.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import ClassVar

import numpy as np

from fallbench.core.intent import LandingIntent
from fallbench.core.learnable import EXPLICIT, INITIAL, LearnableContract, LearnableParams
from fallbench.core.params import ControllerParams
from fallbench.core.robot import Robot
from fallbench.core.simulator import JointCommand, Simulator
from fallbench.core.store import ParameterStore, store_path
from fallbench.errors import InputError

__all__ = ["Controller", "ControllerParams", "JointCommand", "LandingIntent"]


class Controller(ABC):
    """A fall controller.

    The runner calls :meth:`reset` once after the simulator is reset, :meth:`trigger`
    once when the fall is detected (by default when the push ends, as in the paper),
    and :meth:`command` every step. ``command`` returns a :class:`JointCommand`, or
    ``None`` to keep the last one.
    """

    name: ClassVar[str] = "?"
    Params: ClassVar[type[ControllerParams]] = ControllerParams
    #: True if :meth:`command` always returns None (the command only changes at reset
    #: and trigger): the runner may then step the stretches between events in bulk.
    open_loop: ClassVar[bool] = False
    #: The learnable parameters and their lookup key (None: nothing to learn).
    learnable: ClassVar[LearnableContract | None] = None
    #: The robot joints it needs, as ``(group, function)`` pairs with their signs
    #: (robot.yaml ``joints`` and ``signs``): checked before anything runs.
    needs: ClassVar[tuple[tuple[str, str], ...]] = ()
    #: Parameters that choose which store is read (:meth:`store_name`): never taken
    #: from a store's fixed settings.
    store_selectors: ClassVar[frozenset[str]] = frozenset()
    #: Other controllers whose stores this one reads (same learnable parameters, same
    #: key): a controller that extends another.
    compatible_stores: ClassVar[frozenset[str]] = frozenset()

    def __init__(self, robot: Robot, params: ControllerParams | dict | None = None):
        self.robot = robot
        if params is None or isinstance(params, dict):
            #: The parameters the caller (the scenario) set, not the robot's defaults.
            self.given_params = frozenset(params or {})
            params = self.resolved_params(robot, params)
        else:
            self.given_params = frozenset(params.model_fields_set)
        self.params = params
        self.triggered_at_s: float | None = None
        #: What the controller decided (e.g. its step point), stored with the episode.
        self.info: dict = {}
        #: Where the parameters came from (see the module docstring).
        self.params_source = EXPLICIT if self.given_params - LearnableParams.SOURCE_FIELDS \
            else INITIAL
        #: The foot the controller steps with, a link name (None: it does not step).
        self.swing_foot: str | None = None
        joints = robot.joint_names
        self.kp = np.array([robot.gains(j).kp_Nm_per_rad for j in joints])
        self.kd = np.array([robot.gains(j).kd_Nms_per_rad for j in joints])
        posture = robot.standing_posture()
        self.q_stand = np.array([posture[j] for j in joints])

    @classmethod
    def resolved_params(cls, robot: Robot, params: Mapping | None = None) -> ControllerParams:
        """The validated parameters: the robot's defaults for this controller (robot.yaml
        ``controllers: {<name>: ...}``), then ``params`` (the scenario's) on top."""
        return cls.Params.model_validate({**robot.controller_defaults(cls.name),
                                          **(params or {})})

    def standing_command(self) -> JointCommand:
        """Hold the standing posture with the robot's own PD gains."""
        return JointCommand(self.q_stand.copy(), self.kp.copy(), self.kd.copy())

    def intent(self) -> LandingIntent | None:
        """What this controller means to land on (None: it declares nothing, and its
        episodes are reported ``unchecked``)."""
        return None

    def reset(self, sim: Simulator) -> JointCommand | None:
        """Start of an episode (the robot stands). Default: hold the standing posture."""
        self.triggered_at_s = None
        return self.standing_command()

    def trigger(self, t_s: float, sim: Simulator) -> JointCommand | None:
        """The fall has been detected at ``t_s``."""
        self.triggered_at_s = t_s
        return None

    @property
    def holding(self) -> bool:
        """True while :meth:`command` returns None, without reading the simulator, until
        the next :meth:`trigger`: the runner may then step in bulk (MuJoCo: ``rollout``).
        Open-loop controllers always hold; a closed-loop one may hold in some phases."""
        return self.open_loop

    @abstractmethod
    def command(self, t_s: float, sim: Simulator) -> JointCommand | None:
        """Called every step; ``None`` keeps the previous command."""

    # Learnable parameters ------------------------------------------------------------
    @classmethod
    def learnable_for(cls, params: ControllerParams) -> LearnableContract | None:
        """What it learns with these (resolved) parameters: :attr:`learnable` by default.
        A controller whose settings add learnable parameters (the tripod's compliant arms)
        returns the larger contract for them."""
        return cls.learnable

    @classmethod
    def learning_contract(cls, robot: Robot, params: ControllerParams
                          ) -> LearnableContract | None:
        """What ``fallbench learn`` searches on ``robot``: :meth:`learnable_for`, whose
        bounds a controller may narrow to what the robot can reach (the directional
        controller's joint angles: to the joints' ranges)."""
        return cls.learnable_for(params)

    @classmethod
    def store_name(cls, params: ControllerParams) -> str:
        """The name its stores are filed under with these parameters (its name by
        default; a setting that learns other parameters gets its own stores)."""
        return cls.name

    @classmethod
    def store_settings(cls, params: ControllerParams) -> list[ControllerParams]:
        """Every setting whose store a run with ``params`` may read (``params`` itself by
        default; a controller that picks among landings with their own stores lists
        each), so that ``fallbench validate`` checks them all before anything runs."""
        return [params]

    @classmethod
    def store_file(cls, robot: Robot, params: ControllerParams, engine: str) -> Path | None:
        """The store a learnable controller with ``params`` reads on ``engine`` (None for a
        controller without learnable parameters, or one told to use its initial values)."""
        if (cls.learnable_for(params) is None
                or getattr(params, "parameters", "initial") != "learned"):
            return None
        if params.store:
            return Path(params.store)
        return store_path(robot.root, cls.store_name(params), robot.name,
                          params.store_engine or engine)

    def resolve_learnable(self, key: Sequence[float], initial: Mapping[str, float],
                          engine: str) -> dict[str, float]:
        """The learnable values of this episode, looked up once the key is known: those
        the scenario set explicitly, then the store's lookup at ``key`` (with
        ``parameters: learned``; the initial values if the robot has no store for this
        engine), then ``initial``. Sets :attr:`params_source` and records the key, the
        values and the fixed settings in :attr:`info` (``fallbench learn`` reads them)."""
        contract = self.learnable_for(self.params)
        if contract is None:
            raise TypeError(f"controller {self.name} declares no learnable parameters")
        p = self.params
        names = contract.names
        given = {k: getattr(p, k) for k in names if getattr(p, k) is not None}
        if p.learned_at_key is not None and given:
            given = self._moved_to_key(contract, given, p.learned_at_key, key)
        found: dict[str, float] = {}
        sources = [EXPLICIT] if given else []
        path = self.store_file(self.robot, p, engine)
        if path is not None and len(given) < len(names):
            if path.is_file() or p.store:  # an explicit store must exist (checked up front)
                store = ParameterStore.load_cached(path)
                if (store.controller not in self.compatible_stores | {self.name}
                        or set(store.params) - set(names)):
                    raise InputError.at(str(path), "controller", (
                        f"a store of controller '{store.controller}' with "
                        f"{', '.join(store.params)}; {self.name} learns {', '.join(names)}"))
                lookup = store.lookup(key)
                found = lookup.params  # a store of fewer parameters: the rest are initial
                sources.append(f"store:{path.name}#{','.join(lookup.ids)}"
                               f"@{store.engine}/{store.robot}")
                self.info["store_entries"] = lookup.used
                # The fixed parameters the store was learned with, unless set explicitly.
                fixed = {k: v for k, v in store.controller_params.items()
                         if k in type(p).model_fields and k not in self.given_params
                         and k not in self.store_selectors}
                if fixed:
                    self.params = p.model_copy(update=fixed)
                    self.info["store_controller_params"] = fixed
            else:
                self.info["parameter_note"] = f"no store at {path}: initial values"
        if len(given) + len(found) < len(names) and any(
                k not in given and k not in found for k in names):
            sources.append(INITIAL)
        values = {k: float(given.get(k, found.get(k, initial[k]))) for k in names}
        self.params_source = "+".join(sources)
        self.info["key"] = [float(v) for v in key]
        self.info["params"] = values
        self.info["fixed_params"] = self.params.model_dump(
            mode="json", exclude=set(LearnableParams.SOURCE_FIELDS) | set(names))
        return values

    def _moved_to_key(self, contract, given: dict[str, float], there: Sequence[float],
                      here: Sequence[float]) -> dict[str, float]:
        """``learned_at_key``: the explicit values moved from the key they were learned
        at to this episode's (:meth:`LearnableContract.moved`)."""
        if len(there) != len(contract.key):
            raise InputError(f"controller {self.name}: params.learned_at_key: "
                             f"{len(there)} values for the key ({', '.join(contract.key)}); "
                             f"give {len(contract.key)}")
        self.info["learned_at_key"] = [float(v) for v in there]
        return contract.moved(given, there, here)
