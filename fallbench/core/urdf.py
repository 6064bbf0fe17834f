"""The URDF reader every part of fallbench uses (no engine, no pinocchio): links with
their masses and collisions, joints with their limits and dynamics."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path


@dataclass(frozen=True)
class UrdfCollision:
    kind: str  # "box" | "cylinder" | "sphere" | "mesh" (others are kept, not supported)
    size: tuple[float, ...]  # box (x, y, z); cylinder (radius, length); sphere (radius,)
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    filename: str = ""  # mesh: the file (after fallbench.core.description: a hull STL)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class UrdfLink:
    name: str
    mass_kg: float
    collisions: tuple[UrdfCollision, ...]
    com_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the inertial origin, link frame

    @property
    def has_collision(self) -> bool:
        return bool(self.collisions)


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    lower_rad: float
    upper_rad: float
    effort_Nm: float
    velocity_radps: float
    damping_Nms_per_rad: float = 0.0  # <dynamics damping>
    friction_Nm: float = 0.0  # <dynamics friction>


@dataclass(frozen=True)
class UrdfModel:
    name: str
    links: tuple[UrdfLink, ...]
    joints: tuple[UrdfJoint, ...]

    @property
    def total_mass_kg(self) -> float:
        return sum(link.mass_kg for link in self.links)

    @property
    def root(self) -> str:
        children = {j.child for j in self.joints}
        return next(link.name for link in self.links if link.name not in children)

    def joint(self, name: str) -> UrdfJoint:
        return next(j for j in self.joints if j.name == name)

    def parent_joint(self, link: str) -> UrdfJoint | None:
        """The joint whose child is ``link`` (None for the root)."""
        return next((j for j in self.joints if j.child == link), None)

    def child_joints(self, link: str) -> list[UrdfJoint]:
        return [j for j in self.joints if j.parent == link]

    def ancestors(self, link: str) -> list[str]:
        """The links from ``link``'s parent up to the root."""
        out, joint = [], self.parent_joint(link)
        while joint is not None:
            out.append(joint.parent)
            joint = self.parent_joint(joint.parent)
        return out

    def subtree(self, link: str, *, rigid_only: bool = False,
                stop: frozenset[str] = frozenset()) -> list[str]:
        """``link`` and its descendants (only through fixed joints with ``rigid_only``),
        not entering the links in ``stop``."""
        out, todo = [], [link]
        while todo:
            name = todo.pop(0)
            out.append(name)
            todo += [j.child for j in self.child_joints(name) if j.child not in stop
                     and (j.type == "fixed" or not rigid_only)]
        return out


@lru_cache(maxsize=16)
def parse_urdf(path: str | Path) -> UrdfModel:
    root = ET.parse(path).getroot()
    links = []
    for el in root.findall("link"):
        mass = el.find("inertial/mass")
        mass_kg = float(mass.get("value")) if mass is not None else 0.0
        com = el.find("inertial/origin")
        links.append(UrdfLink(el.get("name"), mass_kg,
                              tuple(_collision(c) for c in el.findall("collision")),
                              _floats(com.get("xyz") if com is not None else None, 3)))
    joints = []
    for el in root.findall("joint"):
        limit = el.find("limit")
        lim = {key: float(limit.get(key, 0.0)) if limit is not None else 0.0
               for key in ("lower", "upper", "effort", "velocity")}
        dyn = el.find("dynamics")
        damping, friction = ((float(dyn.get("damping", 0.0)), float(dyn.get("friction", 0.0)))
                             if dyn is not None else (0.0, 0.0))
        joints.append(UrdfJoint(el.get("name"), el.get("type"), el.find("parent").get("link"),
                                el.find("child").get("link"), lim["lower"], lim["upper"],
                                lim["effort"], lim["velocity"], damping, friction))
    return UrdfModel(root.get("name"), tuple(links), tuple(joints))


def _floats(text: str | None, n: int) -> tuple[float, ...]:
    return tuple(float(x) for x in text.split()) if text else (0.0,) * n


def _collision(el: ET.Element) -> UrdfCollision:
    origin = el.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, 3)
    rpy = _floats(origin.get("rpy") if origin is not None else None, 3)
    geom = el.find("geometry")
    shape = geom[0] if geom is not None and len(geom) else None
    if shape is None:
        return UrdfCollision("none", (), xyz, rpy)
    if shape.tag == "box":
        size = _floats(shape.get("size"), 3)
    elif shape.tag == "cylinder":
        size = (float(shape.get("radius")), float(shape.get("length")))
    elif shape.tag == "sphere":
        size = (float(shape.get("radius")),)
    elif shape.tag == "mesh":
        scale = _floats(shape.get("scale"), 3) if shape.get("scale") else (1.0, 1.0, 1.0)
        return UrdfCollision("mesh", (), xyz, rpy, shape.get("filename", ""), scale)
    else:
        size = ()
    return UrdfCollision(shape.tag, size, xyz, rpy)
