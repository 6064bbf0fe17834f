"""Robots are data: a URDF plus metadata (mass, posture, joint groups, gains, roles)."""

from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import Any

from pydantic import Field, PositiveFloat, model_validator

from fallbench.core.params import StrictModel
from fallbench.core.urdf import UrdfModel, parse_urdf
from fallbench.errors import InputError
from fallbench.yamlio import load_yaml

#: Roles every robot must name: the links the core and the controllers need.
REQUIRED_ROLES = (
    "trunk",
    "pelvis",
    "head",
    "left_foot",
    "right_foot",
    "left_hand",
    "right_hand",
    "left_knee",
    "right_knee",
    "imu",
)
#: The roles a real tripod never lands on (the tripod check, the learning penalty).
BODY_ROLES = ("trunk", "pelvis", "head")
#: Roles whose whole kinematic subtree belongs to them (fingers, toes, head cameras).
EXTREMITY_ROLES = ("left_hand", "right_hand", "left_foot", "right_foot", "head")


class Gains(StrictModel):
    kp_Nm_per_rad: PositiveFloat
    kd_Nms_per_rad: float = Field(ge=0)


class RobotMeta(StrictModel):
    """The contents of a robot's ``robot.yaml``."""

    name: str
    urdf: str = Field(description="URDF file, relative to robot.yaml")
    total_mass_kg: PositiveFloat
    height_m: PositiveFloat
    roles: dict[str, str] = Field(description="role -> URDF link name")
    joint_groups: dict[str, list[str]] = Field(description="group -> joint names")
    standing_posture_rad: dict[str, float] = Field(
        description="joint -> angle; joints not listed stand at 0"
    )
    gains: dict[str, Gains] = Field(
        description="joint name or joint group -> PD gains; a joint's own entry wins"
    )
    equal_joints: list[list[str]] = Field(
        default_factory=list, description="joints that are one motor on the real robot "
        "(always the same angle), e.g. NAO's [LHipYawPitch, RHipYawPitch]; controllers that "
        "solve for joint angles keep each group equal")
    controllers: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="controller name -> default parameters for this "
        "robot (a scenario's params override them)")

    @model_validator(mode="after")
    def _roles_complete(self) -> RobotMeta:
        missing = [role for role in REQUIRED_ROLES if role not in self.roles]
        if missing:
            raise ValueError(f"roles missing: {', '.join(missing)}")
        grouped = {j for joints in self.joint_groups.values() for j in joints}
        for group in self.equal_joints:
            unknown = [j for j in group if j not in grouped]
            if len(group) < 2 or unknown:
                raise ValueError(f"equal_joints {group}: give two or more joints of the joint "
                                 "groups" + (f" (not in any: {', '.join(unknown)})"
                                             if unknown else ""))
        return self


class Robot:
    """A robot description: URDF path plus validated metadata.

    Engine backends load ``urdf_path``; nothing here imports an engine.
    """

    def __init__(self, meta: RobotMeta, root: Path, source: Path | None = None):
        self.meta = meta
        self.root = Path(root)
        #: the robot.yaml this robot was read from
        self.source = Path(source) if source is not None else self.root / "robot.yaml"
        self.urdf_path = (self.root / meta.urdf).resolve()
        if not self.urdf_path.is_file():
            raise InputError.at(str(self.source), "urdf", f"no file {self.urdf_path}")

    @classmethod
    def from_yaml(cls, path: str | Path) -> Robot:
        path = Path(path)
        data = load_yaml(path, "robot.yaml")
        if not isinstance(data, dict):
            raise InputError.at(str(path), "-", "a robot.yaml is a mapping of keys to values")
        try:
            meta = RobotMeta.model_validate(data)
        except ValueError as exc:
            raise InputError.at(str(path), "-", str(exc).replace("\n", " ")) from None
        return cls(meta, path.parent, path)

    @property
    def name(self) -> str:
        return self.meta.name

    @property
    def total_mass_kg(self) -> float:
        return self.meta.total_mass_kg

    def link(self, role: str) -> str:
        """The URDF link that plays ``role``; a plain link name passes through."""
        return self.meta.roles.get(role, role)

    @cached_property
    def urdf(self) -> UrdfModel:
        return parse_urdf(self.urdf_path)

    @cached_property
    def joint_names(self) -> list[str]:
        """Actuated joints in URDF order: the order of every joint vector in fallbench."""
        return [j.name for j in self.urdf.joints if j.type != "fixed"]

    @cached_property
    def link_names(self) -> list[str]:
        """All URDF links in URDF order: the order of every per-link array."""
        return [link.name for link in self.urdf.links]

    def description_files(self) -> list[Path]:
        """The files that describe this robot (what an episode's result depends on)."""
        return [self.source, self.urdf_path]

    def role_links(self, role: str) -> tuple[str, ...]:
        """The links that make up ``role``: its link and what is rigidly attached to it
        (covers, sensors) or, for the hands, feet and head (:data:`EXTREMITY_ROLES`), its
        whole subtree (fingers, toes, cameras); another role's links are left out."""
        own = self.link(role)
        others = frozenset(self.link(r) for r in self.meta.roles) - {own}
        return tuple(self.urdf.subtree(own, rigid_only=role not in EXTREMITY_ROLES,
                                       stop=others))

    def chain_links(self, from_role: str, to_role: str) -> tuple[str, ...]:
        """The links strictly between two roles on the kinematic tree, with what is
        rigidly attached to them: the arm between the trunk and a hand, say."""
        start, end = self.link(from_role), self.link(to_role)
        up_end, up_start = [end, *self.urdf.ancestors(end)], [start, *self.urdf.ancestors(start)]
        common = next(x for x in up_end if x in up_start)
        path = up_end[1:up_end.index(common)] + up_start[1:up_start.index(common)]
        if common not in (start, end):
            path.append(common)
        roles = frozenset(self.link(r) for r in self.meta.roles)
        out: list[str] = []
        for link in path:
            if link in roles:
                continue
            out += [x for x in self.urdf.subtree(link, rigid_only=True, stop=roles | set(path))
                    if x not in out]
        return tuple(out)

    def group(self, name: str) -> list[str]:
        return list(self.meta.joint_groups[name])

    def controller_defaults(self, controller: str) -> dict[str, Any]:
        """This robot's default parameters of ``controller`` (robot.yaml ``controllers``)."""
        return dict(self.meta.controllers.get(controller, {}))

    def standing_posture(self) -> dict[str, float]:
        return {j: float(self.meta.standing_posture_rad.get(j, 0.0)) for j in self.joint_names}

    def gains(self, joint: str) -> Gains:
        if joint in self.meta.gains:
            return self.meta.gains[joint]
        for group, joints in self.meta.joint_groups.items():
            if joint in joints and group in self.meta.gains:
                return self.meta.gains[group]
        raise InputError.at(
            str(self.root / "robot.yaml"), "gains", f"no gains for joint '{joint}'"
        )
