"""Tripod parameters indexed by the GFPE of the push that they were learned for.

A store is a readable JSON file kept with the robot
(``robots/<robot>/tripod_store_<engine>.json``)::

    {"robot": "fullsize", "engine": "mujoco", "frame": "...",
     "controller_params": {"trunk_pitch_deg": 55.0}, "entries": [
        {"gfpe_m": [0.16, -0.02], "push_N": 280, "angle_deg": 0,
         "params": {"step_x_m": ..., "step_y_m": ..., "left_shoulder_pitch_deg": ..., ...},
         "provenance": {"engine": ..., "robot": ..., "learner": ..., "trials": ...,
                        "cost_before": ..., "cost_after": ...}}, ...]}

Positions are in the world frame of the initial stance (origin between the feet, x
forward).

Lookup rule (:meth:`ParameterStore.lookup`), for the GFPE ``g`` of a new push:

1. the entries within ``radius_m`` of ``g`` (at most ``k`` nearest) are blended with
   inverse-distance weights ``1 / (d + eps)``; an entry closer than ``eps`` is used as is;
2. no entry within ``radius_m``: the nearest entry alone is used;
3. the step point is blended as an *offset from its entry's GFPE* and added to ``g``, so a
   step learned for one push moves with the GFPE of the next; the shoulder angles are
   blended as they are.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fallbench.errors import InputError
from fallbench.fileio import atomic_write_text

SIX = ("step_x_m", "step_y_m", "left_shoulder_pitch_deg", "left_shoulder_roll_deg",
       "right_shoulder_pitch_deg", "right_shoulder_roll_deg")
FRAME = "world frame of the initial stance: origin between the feet, x forward, z up"
RULE = ("inverse-distance blend of the <= k nearest entries within radius_m of the GFPE "
        "(nearest only if none is that close); steps blended as offsets from their GFPE")


@dataclass
class Lookup:
    params: dict[str, float]
    used: list[tuple[int, float]]  # (entry index, weight)


class ParameterStore:
    def __init__(self, robot: str, engine: str, entries: list[dict] | None = None,
                 *, k: int = 3, radius_m: float = 0.08, eps_m: float = 1e-3,
                 controller_params: dict | None = None):
        self.robot, self.engine = robot, engine
        #: the controller's fixed (not learned) parameters during learning; the controller
        #: uses them with the store's parameters unless a scenario sets them
        self.controller_params = dict(controller_params or {})
        self.entries = list(entries or [])
        self.k, self.radius_m, self.eps_m = k, radius_m, eps_m

    # Files ---------------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path) -> ParameterStore:
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise InputError.at(str(path), "store", "parameter store not found (run "
                                "`fallbench learn` or use the initial parameters)") from None
        except json.JSONDecodeError as exc:
            raise InputError.at(str(path), f"line {exc.lineno}", f"invalid JSON: {exc.msg}"
                                ) from None
        rule = data.get("lookup", {})
        store = cls(data.get("robot", "?"), data.get("engine", "?"), data.get("entries", []),
                    k=rule.get("k", 3), radius_m=rule.get("radius_m", 0.08),
                    eps_m=rule.get("eps_m", 1e-3),
                    controller_params=data.get("controller_params", {}))
        for i, entry in enumerate(store.entries):
            missing = [key for key in SIX if key not in entry.get("params", {})]
            if missing or len(entry.get("gfpe_m", ())) != 2:
                raise InputError.at(str(path), f"entries[{i}]", "needs gfpe_m [x, y] and "
                                    f"params with {', '.join(SIX)}")
        return store

    _cache: dict[Path, tuple[int, ParameterStore]] = {}

    @classmethod
    def load_cached(cls, path: str | Path) -> ParameterStore:
        """:meth:`load`, read again only when the file changes (controllers look the store
        up once per episode; treat the result as read-only)."""
        path = Path(path).resolve()
        mtime = path.stat().st_mtime_ns
        hit = cls._cache.get(path)
        if hit is None or hit[0] != mtime:
            hit = cls._cache[path] = (mtime, cls.load(path))
        return hit[1]

    def save(self, path: str | Path) -> None:
        data = {
            "robot": self.robot, "engine": self.engine, "frame": FRAME,
            "controller_params": self.controller_params,
            "lookup": {"rule": RULE, "k": self.k, "radius_m": self.radius_m,
                       "eps_m": self.eps_m},
            "entries": self.entries,
        }
        atomic_write_text(path, json.dumps(data, indent=1) + "\n")

    def add(self, gfpe_xy, params: dict[str, float], **extra) -> None:
        self.entries.append({"gfpe_m": [float(gfpe_xy[0]), float(gfpe_xy[1])],
                             "params": {k: float(params[k]) for k in SIX}, **extra})

    # Lookup --------------------------------------------------------------------------
    def lookup(self, gfpe_xy) -> Lookup:
        if not self.entries:
            raise ValueError("the parameter store is empty")
        g = np.asarray(gfpe_xy, float)[:2]
        keys = np.array([e["gfpe_m"] for e in self.entries], float)
        dist = np.linalg.norm(keys - g, axis=1)
        order = np.argsort(dist, kind="stable")
        near = [i for i in order[: self.k] if dist[i] <= self.radius_m] or [int(order[0])]
        if dist[near[0]] < self.eps_m:
            near = [int(near[0])]
        w = np.array([1.0 / (dist[i] + self.eps_m) for i in near])
        w /= w.sum()
        out = {}
        for key in SIX:
            vals = []
            for i in near:
                value = self.entries[i]["params"][key]
                if key in ("step_x_m", "step_y_m"):  # as an offset from its own GFPE
                    axis = 0 if key == "step_x_m" else 1
                    value = value - keys[i, axis] + g[axis]
                vals.append(value)
            out[key] = float(np.dot(w, vals))
        return Lookup(out, [(int(i), float(wi)) for i, wi in zip(near, w)])


def default_store_path(robot_root: Path, engine: str) -> Path:
    return Path(robot_root) / f"tripod_store_{engine}.json"
