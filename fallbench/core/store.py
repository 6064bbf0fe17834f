"""Learned controller parameters, indexed by the lookup key of the push they were
learned for (the GFPE, for the tripod).

A store is a readable JSON file kept with the robot,
``<robot folder>/stores/<controller>-<robot>-<engine>.json`` (:func:`store_path`)::

    {"format": 2, "controller": "tripod", "robot": "fullsize", "engine": "mujoco",
     "key": {"fields": ["gfpe_x_m", "gfpe_y_m"], "unit": "m", "description": "..."},
     "offsets": {"step_x_m": "gfpe_x_m", "step_y_m": "gfpe_y_m"},
     "controller_params": {"trunk_pitch_deg": 55.0, ...},
     "lookup": {"rule": "...", "k": 3, "radius": 0.08, "eps": 0.001},
     "learned_with": {"timestep_s": 0.001, "settle_s": 0.5, "engine_settings": {...}},
     "entries": [
        {"id": "280N_0deg", "key": [0.16, -0.02], "push_N": 280, "angle_deg": 0,
         "params": {"step_x_m": ..., ...},
         "provenance": {"engine": ..., "robot": ..., "learner": ..., "trials": ...}}, ...]}

Lookup rule (:meth:`ParameterStore.lookup`), for the key ``g`` of a new push:

1. the entries within ``radius`` of ``g`` (at most ``k`` nearest) are blended with
   inverse-distance weights ``1 / (d + eps)``; an entry closer than ``eps`` is used as is;
2. no entry within ``radius``: the nearest entry alone is used;
3. a parameter listed in ``offsets`` (the tripod's step point) is blended as an offset
   from its entry's key component and added to ``g``'s, so a step learned for one push
   moves with the GFPE of the next; the others are blended as they are.

``learned_with`` (written by ``fallbench learn`` since 2026-12-25; absent in older stores)
holds the conditions the trials ran under: the time step, the settling time and the
engine's settings with every default filled in, so a run under other conditions can say
so (:func:`condition_differences`) even after a default changes.

Every number in a store must be finite; a store that is not what this module writes is
refused with one ``FILE: FIELD: problem`` line.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fallbench.errors import InputError
from fallbench.fileio import atomic_write_text

FORMAT = 2
RULE = ("inverse-distance blend of the <= k nearest entries within `radius` of the key "
        "(nearest only if none is that close); parameters in `offsets` blended as offsets "
        "from their entry's key")


def store_path(robot_root: str | Path, controller: str, robot: str, engine: str) -> Path:
    """Where a robot keeps the parameters of ``controller`` learned on ``engine``."""
    return Path(robot_root) / "stores" / f"{controller}-{robot}-{engine}.json"


@dataclass
class Lookup:
    params: dict[str, float]
    used: list[tuple[int, float]]  # (entry index, weight)
    ids: list[str] = field(default_factory=list)  # the ids of the entries used


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


class ParameterStore:
    def __init__(self, controller: str, robot: str, engine: str, *, key_fields: list[str],
                 params: list[str], offsets: dict[str, str] | None = None,
                 entries: list[dict] | None = None, key_unit: str = "",
                 key_description: str = "", k: int = 3, radius: float = 0.08,
                 eps: float = 1e-3, controller_params: dict | None = None,
                 learned_with: dict | None = None):
        self.controller, self.robot, self.engine = controller, robot, engine
        self.key_fields, self.params = list(key_fields), list(params)
        self.key_unit, self.key_description = key_unit, key_description
        self.offsets = dict(offsets or {})
        #: the controller's fixed (not learned) parameters during learning; the controller
        #: uses them with the store's parameters unless a scenario sets them
        self.controller_params = dict(controller_params or {})
        self.entries = list(entries or [])
        #: the conditions of the learning trials (see the module); None if not recorded
        self.learned_with = dict(learned_with) if learned_with else None
        self.k, self.radius, self.eps = k, radius, eps

    # Files ---------------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path) -> ParameterStore:
        path = Path(path)
        source = str(path)
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise InputError.at(source, "-", "parameter store not found (run `fallbench "
                                "learn`, or run the initial parameters)") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError.at(source, "-", f"cannot read the store ({exc})") from None
        except json.JSONDecodeError as exc:
            raise InputError.at(source, f"line {exc.lineno}", f"invalid JSON: {exc.msg}"
                                ) from None
        except RecursionError:
            raise InputError.at(source, "-", "nested too deeply to be a store") from None
        return cls.from_json(data, source)

    @classmethod
    def from_json(cls, data: Any, source: str) -> ParameterStore:
        def bad(field_name: str, problem: str) -> InputError:
            return InputError.at(source, field_name, problem)

        if not isinstance(data, dict):
            raise bad("-", "a store is a JSON object (written by `fallbench learn`)")
        if data.get("format") != FORMAT:
            raise bad("format", f"store format {data.get('format')!r}, expected {FORMAT} "
                      "(relearn with `fallbench learn`)")
        for name in ("controller", "robot", "engine"):
            if not isinstance(data.get(name), str):
                raise bad(name, "missing (the controller, robot and engine it was learned for)")
        key, lookup = data.get("key"), data.get("lookup", {})
        if not isinstance(key, dict) or not isinstance(key.get("fields"), list) or not all(
                isinstance(f, str) for f in key["fields"]) or not key["fields"]:
            raise bad("key.fields", "the names of the lookup key's components are missing")
        params = data.get("params")
        if not isinstance(params, list) or not all(isinstance(p, str) for p in params):
            raise bad("params", "the names of the learned parameters are missing")
        offsets = data.get("offsets", {})
        if not isinstance(offsets, dict) or any(
                p not in params or f not in key["fields"] for p, f in offsets.items()):
            raise bad("offsets", "each offset maps a learned parameter to a key component")
        if not isinstance(lookup, dict):
            raise bad("lookup", "must be an object")
        rule = {}
        for name, default in (("k", 3), ("radius", 0.08), ("eps", 1e-3)):
            value = lookup.get(name, default)
            if not _finite(value) or value <= 0:
                raise bad(f"lookup.{name}", f"must be a finite number > 0 (got {value!r})")
            rule[name] = value
        fixed = data.get("controller_params", {})
        if not isinstance(fixed, dict):
            raise bad("controller_params", "must be an object")
        learned_with = data.get("learned_with")
        if learned_with is not None and not isinstance(learned_with, dict):
            raise bad("learned_with", "must be an object (the conditions of the learning)")
        entries = data.get("entries")
        if not isinstance(entries, list) or not entries:
            raise bad("entries", "no entries (relearn with `fallbench learn`)")
        for i, entry in enumerate(entries):
            where = f"entries[{i}]"
            if not isinstance(entry, dict):
                raise bad(where, "each entry is an object")
            values = entry.get("key")
            if not isinstance(values, list) or len(values) != len(key["fields"]):
                raise bad(f"{where}.key", f"needs {len(key['fields'])} numbers "
                          f"({', '.join(key['fields'])})")
            if not all(_finite(v) for v in values):
                raise bad(f"{where}.key", f"every value must be a finite number (got {values})")
            p = entry.get("params")
            if not isinstance(p, dict) or any(name not in p for name in params):
                raise bad(f"{where}.params", f"needs {', '.join(params)}")
            for name in params:
                if not _finite(p[name]):
                    raise bad(f"{where}.params.{name}",
                              f"must be a finite number (got {p[name]!r})")
            if not isinstance(entry.get("id"), str):
                raise bad(f"{where}.id", "missing (the push it was learned for)")
        return cls(data["controller"], data["robot"], data["engine"], key_fields=key["fields"],
                   params=params, offsets=offsets, entries=entries,
                   key_unit=key.get("unit", ""), key_description=key.get("description", ""),
                   k=int(rule["k"]), radius=float(rule["radius"]), eps=float(rule["eps"]),
                   controller_params=fixed, learned_with=learned_with)

    _cache: dict[Path, tuple[int, ParameterStore]] = {}

    @classmethod
    def load_cached(cls, path: str | Path) -> ParameterStore:
        """:meth:`load`, read again only when the file changes (controllers look the store
        up once per episode; treat the result as read-only)."""
        path = Path(path).resolve()
        try:
            mtime = path.stat().st_mtime_ns
        except FileNotFoundError:
            return cls.load(path)  # the one-line error
        hit = cls._cache.get(path)
        if hit is None or hit[0] != mtime:
            hit = cls._cache[path] = (mtime, cls.load(path))
        return hit[1]

    def to_json(self) -> dict:
        return {
            "format": FORMAT, "controller": self.controller, "robot": self.robot,
            "engine": self.engine,
            "key": {"fields": self.key_fields, "unit": self.key_unit,
                    "description": self.key_description},
            "params": self.params, "offsets": self.offsets,
            "controller_params": self.controller_params,
            "lookup": {"rule": RULE, "k": self.k, "radius": self.radius, "eps": self.eps},
            **({"learned_with": self.learned_with} if self.learned_with else {}),
            "entries": self.entries,
        }

    def save(self, path: str | Path) -> None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, json.dumps(self.to_json(), indent=1) + "\n")

    def add(self, entry_id: str, key, params: dict[str, float], **extra) -> None:
        self.entries.append({"id": entry_id, "key": [float(v) for v in key],
                             "params": {k: float(params[k]) for k in self.params}, **extra})

    # Lookup --------------------------------------------------------------------------
    def lookup(self, key) -> Lookup:
        if not self.entries:
            raise ValueError("the parameter store is empty")
        g = np.asarray(key, float)[: len(self.key_fields)]
        keys = np.array([e["key"] for e in self.entries], float)
        dist = np.linalg.norm(keys - g, axis=1)
        order = np.argsort(dist, kind="stable")
        near = [i for i in order[: self.k] if dist[i] <= self.radius] or [int(order[0])]
        if dist[near[0]] < self.eps:
            near = [int(near[0])]
        w = np.array([1.0 / (dist[i] + self.eps) for i in near])
        w /= w.sum()
        axis_of = {name: self.key_fields.index(f) for name, f in self.offsets.items()}
        out = {}
        for name in self.params:
            vals = []
            for i in near:
                value = self.entries[i]["params"][name]
                if name in axis_of:  # as an offset from its own key
                    axis = axis_of[name]
                    value = value - keys[i, axis] + g[axis]
                vals.append(value)
            out[name] = float(np.dot(w, vals))
        return Lookup(out, [(int(i), float(wi)) for i, wi in zip(near, w)],
                      [self.entries[int(i)]["id"] for i in near])


def learning_conditions(timestep_s: float, settle_s: float, engine_settings) -> dict:
    """``learned_with`` for trials run at ``timestep_s`` after ``settle_s`` with
    ``engine_settings`` (the engine's settings model, every default filled in)."""
    return {"timestep_s": float(timestep_s), "settle_s": float(settle_s),
            "engine_settings": engine_settings.model_dump(mode="json")}


def condition_differences(learned_with: dict | None, now: dict) -> list[str]:
    """What differs between a store's ``learned_with`` and the conditions ``now`` (the
    same form), one ``name: learned -> now`` string each; [] if the store records none."""
    if not learned_with:
        return []
    flat_then, flat_now = _flat(learned_with), _flat(now)
    return [f"{k}: {flat_then.get(k, 'unset')!r} -> {flat_now.get(k, 'unset')!r}"
            for k in sorted(set(flat_then) | set(flat_now))
            if flat_then.get(k) != flat_now.get(k)]


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, name + "."))
        else:
            out[name] = v
    return out
