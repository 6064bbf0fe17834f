"""What a controller means to land on, and the check of an episode against it.

A controller declares a :class:`LandingIntent` (:meth:`Controller.intent`): the contacts
it aims for, in order, and the links that must never touch the ground. The runner
checks every episode against its controller's own declaration
(:func:`check_landing`) and writes the verdict to ``summary.csv``
(``landing_as_intended``: ``yes``, ``no``, ``unchecked`` or ``not_applicable``, with the
reason in ``landing_detail``). A controller that declares nothing is ``unchecked``, never
"ok". A controller built for some push directions only declares them
(``push_angles_deg``); a push from elsewhere is ``not_applicable``: reported as such,
never as a failure.

The check reads the first impact time of each link (the impact links of
:mod:`fallbench.metrics`: the stance feet's continuous support is not an impact):

1. no link of ``forbidden`` touches, at any time;
2. every stage touches: all of its groups (``require="all"``) or at least one
   (``require="any"``); a group (one role: a hand and its fingers, say) touches when any
   of its links does;
3. the stages touch in order: each stage is complete before the next one starts;
4. until the last stage starts, nothing touches but the stages' links and ``allowed``
   (so "knees first" means that no other link lands before a knee).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

YES, NO, UNCHECKED, NOT_APPLICABLE = "yes", "no", "unchecked", "not_applicable"


#: Pushes from behind within 45 deg either side: the forward falls (the paper's pushes
#: are at 0 to 30 deg), what the tripod and the knee fall are built for.
FORWARD_FALLS_DEG = (-45.0, 45.0)


def wrap_deg(angle_deg: float) -> float:
    """``angle_deg`` in [-180, 180)."""
    return (float(angle_deg) + 180.0) % 360.0 - 180.0


@dataclass(frozen=True)
class Stage:
    """One step of the intended contact sequence: groups of links that land together."""

    #: name -> links of one role (e.g. ``"left_hand": ("l_hand",)``)
    groups: Mapping[str, tuple[str, ...]]
    require: Literal["all", "any"] = "all"

    @property
    def links(self) -> set[str]:
        return {link for links in self.groups.values() for link in links}

    def describe(self) -> str:
        names = list(self.groups)
        if len(names) == 1:
            return names[0]
        joiner = " and " if self.require == "all" else " or "
        return ("both " if self.require == "all" and len(names) == 2 else "") + joiner.join(names)


@dataclass(frozen=True)
class LandingIntent:
    """The contact sequence a controller aims for (see the module docstring)."""

    description: str
    sequence: tuple[Stage, ...] = ()
    #: name -> links that must never touch the ground
    forbidden: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    #: links that may touch at any time (the feet, usually)
    allowed: frozenset[str] = frozenset()
    #: the push directions it is built for, (low, high) in deg of the push's convention
    #: (0: from behind, positive: toward the right), inclusive; None: every direction
    push_angles_deg: tuple[float, float] | None = None

    def applies_to(self, angle_deg: float) -> bool:
        """Whether a push at ``angle_deg`` is one this controller is built for."""
        if self.push_angles_deg is None:
            return True
        low, high = self.push_angles_deg
        a = wrap_deg(angle_deg)
        return any(low - 1e-9 <= x <= high + 1e-9 for x in (a, a - 360.0, a + 360.0))

    def to_json(self) -> dict:
        return {"description": self.description,
                "sequence": [{"groups": {k: list(v) for k, v in s.groups.items()},
                              "require": s.require} for s in self.sequence],
                "forbidden": {k: list(v) for k, v in self.forbidden.items()},
                "allowed": sorted(self.allowed),
                "push_angles_deg": (list(self.push_angles_deg)
                                    if self.push_angles_deg is not None else None)}


def check_landing(intent: LandingIntent | None, first_contact_s: Mapping[str, float],
                  angle_deg: float | None = None) -> tuple[str, str]:
    """``(verdict, detail)`` of an episode pushed at ``angle_deg`` whose links first
    touched at ``first_contact_s`` (link -> time, impact links only). ``verdict`` is
    ``yes``, ``no``, ``unchecked`` or ``not_applicable``."""
    if intent is None:
        return UNCHECKED, "the controller declares no landing intent"
    if angle_deg is not None and not intent.applies_to(angle_deg):
        low, high = intent.push_angles_deg
        return NOT_APPLICABLE, (f"built for pushes at {low:g} to {high:g} deg, not "
                                f"{angle_deg:g} deg")
    t = dict(first_contact_s)
    for name, links in intent.forbidden.items():
        hit = sorted((t[x], x) for x in links if x in t)
        if hit:
            return NO, f"forbidden contact: {name} ({hit[0][1]} at {hit[0][0]:.3f} s)"
    previous_end, previous = -math.inf, ""
    for stage in intent.sequence:
        times = {name: min((t[x] for x in links if x in t), default=math.inf)
                 for name, links in stage.groups.items()}
        touched = {name: v for name, v in times.items() if math.isfinite(v)}
        missing = [name for name in stage.groups if name not in touched]
        if not touched or (stage.require == "all" and missing):
            return NO, f"never touched: {', '.join(missing)}"
        start = min(touched.values())
        if start < previous_end:
            return NO, f"{stage.describe()} touched before {previous} was complete"
        previous_end = max(touched.values()) if stage.require == "all" else start
        previous = stage.describe()
    if intent.sequence:
        last = intent.sequence[-1]
        last_start = min(t[x] for x in last.links if x in t)
        expected = set().union(*(s.links for s in intent.sequence)) | set(intent.allowed)
        early = sorted((v, x) for x, v in t.items() if x not in expected and v < last_start)
        if early:
            return NO, (f"{early[0][1]} touched at {early[0][0]:.3f} s, before "
                        f"{last.describe()}")
    return YES, ""
