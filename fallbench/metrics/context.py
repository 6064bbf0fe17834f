"""One episode as the metrics see it: its record, its robot, and what is shared."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from fallbench.config.learning import DamageSpec
from fallbench.core.recording import EpisodeRecord
from fallbench.core.robot import Robot
from fallbench.metrics.impacts import LinkImpact, link_impacts
from fallbench.physics.kinematics import Kinematics


@dataclass
class EpisodeData:
    """A derived episode (:meth:`Kinematics.derive` done) handed to every metric provider.

    Providers read the record and the robot's roles only through this object, so a
    metric means the same for every robot and engine.
    """

    record: EpisodeRecord
    robot: Robot
    kin: Kinematics
    gravity_mps2: float  # the engine's own gravity (m/s^2)
    swing_foot: str | None = None  # the link the controller steps with (None: no step)
    #: the standing CoM height (m): the yardstick of the robot-relative terms
    standing_com_m: float | None = None
    #: the scenario's ``damage:`` weights (None: the defaults)
    damage: DamageSpec | None = None
    #: a landing stops high when the final CoM is at least this fraction of standing
    min_final_com_fraction: float = 0.5

    def once(self, compute):
        """``compute(self)``, computed once for this episode: a metric that reads
        another's values (the damage score) calls it through here, and so does that
        metric's own provider."""
        cache = self.__dict__.setdefault("_once", {})
        if compute not in cache:
            cache[compute] = compute(self)
        return cache[compute]

    @property
    def dt(self) -> float:
        return self.record.timestep_s

    @cached_property
    def start(self) -> int:
        """The first sample at or after the push start: metrics look from here on."""
        rec = self.record
        return int(np.searchsorted(rec.time_s, rec.meta["push_start_s"] - 0.5 * self.dt))

    @cached_property
    def feet(self) -> list[str]:
        """The links of both feet: their continuous support is not an impact."""
        return [*self.robot.role_links("left_foot"), *self.robot.role_links("right_foot")]

    @cached_property
    def impacts(self) -> list[LinkImpact]:
        """Every link's impact from the push on (:func:`link_impacts`)."""
        support = [self.record.link_index(f) for f in self.feet]
        return link_impacts(self.record, self.start, support, self.kin)

    @cached_property
    def order(self) -> list[LinkImpact]:
        """The impacts by first contact (ties by URDF link order)."""
        rec = self.record
        return sorted(self.impacts, key=lambda imp: (imp.first_contact_s,
                                                     rec.link_index(imp.link)))

    @cached_property
    def first_contact_s(self) -> dict[str, float]:
        """link -> its first impact time (s)."""
        return {imp.link: imp.first_contact_s for imp in self.impacts}

    def peak_of(self, links, attr: str = "peak_N") -> float:
        """The largest ``attr`` of the impacts of ``links`` (0 if none touched)."""
        by_link = {imp.link: imp for imp in self.impacts}
        return max((getattr(by_link[x], attr) for x in links if x in by_link), default=0.0)
