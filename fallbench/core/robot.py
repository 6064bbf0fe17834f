"""Robots are data: a URDF plus a ``robot.yaml`` that says what its parts mean.

``robot.yaml`` (the full reference, with a worked example, is ``docs/robots.md``):

- ``urdf``: a file (relative to robot.yaml) or ``{package: NAME, path: REL}``, a URDF
  inside an installed ROS-style package (``package_paths`` adds folders to look in);
- ``roles``: the links the core and the controllers need (:data:`REQUIRED_ROLES`);
- ``joints``: a semantic joint map, group -> function -> joint (``left_leg: {hip_pitch:
  ..., knee: ...}``); the groups' joints are also what gains and controllers address;
- ``signs``: per function, the sign of the joint angle that makes the motion
  :data:`FUNCTIONS` names (both sides alike, or ``{left: 1, right: -1}``);
- ``straight_arms_rad``: the arm joints' angles with the arms hanging straight down
  (a robot whose elbow is bent at 0, like the G1, says so here);
- ``standing_posture_rad``, ``gains``, ``equal_joints``, ``controllers`` (a
  controller's defaults for this robot), ``collision_from_visual``, ``collision_box``;
- ``protected_parts``: the parts that must not be hit (a role or a link -> the force
  that counts as a hit; default: the head at 5 % of the robot's weight).

Every name is checked against the URDF when the robot is built (a role naming no link,
a misspelt posture joint, a mass that is not the URDF's: one line, before anything
runs), and the URDF is prepared once for every engine
(:mod:`fallbench.core.description`).
"""

from __future__ import annotations

import difflib
import math
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, PositiveFloat, ValidationError, field_validator, model_validator

from fallbench.core.description import PreparedUrdf, display_urdf, prepare_urdf
from fallbench.core.packages import find_package, package_roots
from fallbench.core.params import StrictModel
from fallbench.core.urdf import UrdfModel, parse_urdf
from fallbench.core.validation import format_validation_error
from fallbench.errors import InputError, NotARobotFile
from fallbench.yamlio import load_yaml

STANDARD_GRAVITY_MPS2 = 9.81  # m/s^2, the weight behind robot-relative forces (engines' default)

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
#: The motion a positive sign means, per joint function (``signs`` in robot.yaml).
FUNCTIONS = {
    "hip_pitch": "hip flexion: the thigh forward",
    "hip_roll": "hip abduction: the leg outward",
    "hip_yaw": "the leg's toes outward",
    "knee": "knee flexion",
    "ankle_pitch": "plantar flexion: the toes down",
    "ankle_roll": "the sole's outer edge up",
    "shoulder_pitch": "shoulder flexion: the arm raised forward",
    "shoulder_roll": "shoulder abduction: the arm outward",
    "shoulder_yaw": "the upper arm turned outward",
    "elbow": "elbow flexion",
    "waist_pitch": "the trunk bent forward",
    "waist_roll": "the trunk bent to the left",
    "waist_yaw": "the trunk turned to the left",
    "head_pitch": "neck flexion: the chin toward the chest",
}
SIDES = ("left", "right")


class Gains(StrictModel):
    kp_Nm_per_rad: PositiveFloat
    kd_Nms_per_rad: float = Field(ge=0)


class UrdfRef(StrictModel):
    """Where the URDF is: a file, or a path inside an installed package."""

    file: str | None = Field(None, description="a file, relative to robot.yaml")
    package: str | None = Field(None, description="a ROS-style package name, e.g. "
                                "example-robot-data (see package_paths)")
    path: str | None = Field(None, description="the URDF's path inside the package")

    @model_validator(mode="after")
    def _one(self) -> UrdfRef:
        if (self.file is None) == (self.package is None) or (self.package and not self.path):
            raise ValueError("give either `file`, or `package` and `path`")
        return self


#: A protected part's default hit force, as a fraction of the robot's weight m g.
DEFAULT_HIT_FRACTION_OF_WEIGHT = 0.05


class ProtectedPart(StrictModel):
    """One part that must not be hit (``protected_parts`` in robot.yaml)."""

    hit_force_N: PositiveFloat | None = Field(
        None, description="a contact force above this counts as a hit (default: "
        f"{100 * DEFAULT_HIT_FRACTION_OF_WEIGHT:g} % of the robot's weight)")


class RobotMeta(StrictModel):
    """The contents of a robot's ``robot.yaml`` (see the module docstring)."""

    name: str = Field(pattern=r"^[A-Za-z0-9_]+$")
    description: str = ""
    urdf: str | UrdfRef = Field(description="the URDF: a file relative to robot.yaml, or "
                                "{package: NAME, path: REL}")
    package_paths: list[str] = Field(
        default_factory=list, description="folders (relative to robot.yaml) that hold "
        "packages its URDF names with package://")
    collision_from_visual: dict[str, Literal["hull", "box"]] = Field(
        default_factory=dict, description="link -> hull | box: the link's visual meshes "
        "collide instead of its URDF collision (their convex hulls, or one box around them): "
        "a hand or a foot the URDF gives no real collision")
    collision_box: list[str] = Field(
        default_factory=list, description="links that collide as one box around their own "
        "collision geometry, aligned with the link: mesh soles made flat (on PyBullet a robot "
        "standing on convex meshes rocks)")
    total_mass_kg: PositiveFloat = Field(description="checked against the URDF to 0.1 %")
    base_yaw_deg: float = Field(
        0.0, ge=-180.0, le=180.0, description="the yaw (about z, deg) the URDF's root link is "
        "placed with so that the robot faces world +x: 0 for a root whose x axis points "
        "forward, 180 for one whose x points backward (the iCub's)")
    height_m: PositiveFloat | None = Field(
        None, description="the standing robot's height, checked by `fallbench check-robot`")
    roles: dict[str, str] = Field(description="role -> URDF link name")
    joints: dict[str, dict[str, str]] = Field(
        description="group -> {function -> joint}: left_leg, right_leg, left_arm, "
        "right_arm, waist, head, ... (functions: hip_pitch, knee, elbow, ...)")
    signs: dict[str, Literal[1, -1] | dict[Literal["left", "right"], Literal[1, -1]]] = Field(
        default_factory=dict, description="function -> the sign of the joint angle that "
        "makes its motion (fallbench.core.robot.FUNCTIONS), or {left: s, right: s}")
    straight_arms_rad: dict[str, float] = Field(
        default_factory=dict, description="arm joint -> angle with the arms hanging "
        "straight down (joints not listed: 0)")
    standing_posture_rad: dict[str, float] = Field(
        description="joint -> angle; joints not listed stand at 0")
    gains: dict[str, Gains] = Field(
        description="joint name or joint group -> PD gains; a joint's own entry wins")
    equal_joints: list[list[str]] = Field(
        default_factory=list, description="joints that are one motor on the real robot "
        "(always the same angle), e.g. NAO's [LHipYawPitch, RHipYawPitch]; controllers that "
        "solve for joint angles keep each group equal")
    controllers: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="controller name -> default parameters for this "
        "robot (a scenario's params override them)")
    protected_parts: dict[str, ProtectedPart] = Field(
        default_factory=lambda: {"head": ProtectedPart()}, description="role or link -> "
        "{hit_force_N}: the parts that must not be hit (the head, cameras, the IMU's link); "
        "a role covers its links (role_links), a link its rigidly attached links")

    @field_validator("roles")
    @classmethod
    def _every_role(cls, roles: dict) -> dict:
        missing = [role for role in REQUIRED_ROLES if role not in roles]
        if missing:
            raise ValueError(f"missing: {', '.join(missing)} (every robot names "
                             f"{', '.join(REQUIRED_ROLES)})")
        return roles

    @field_validator("signs")
    @classmethod
    def _known_functions(cls, signs: dict) -> dict:
        unknown = sorted(set(signs) - set(FUNCTIONS))
        if unknown:
            raise ValueError(f"unknown function(s) {', '.join(unknown)} (known: "
                             f"{', '.join(FUNCTIONS)})")
        return signs


#: How far outside a joint's URDF limits a declared posture angle may be (rounding).
LIMIT_TOL_RAD = 1e-4


def _suggest(name: str, known) -> str:
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


class Robot:
    """A robot description: its URDF (prepared for every engine) and validated metadata.

    Engine backends load ``urdf_path`` (the prepared URDF); nothing here imports an
    engine.
    """

    def __init__(self, meta: RobotMeta, root: Path, source: Path | None = None):
        self.meta = meta
        self.root = Path(root)
        #: the robot.yaml this robot was read from
        self.source = Path(source) if source is not None else self.root / "robot.yaml"
        yaml_name = str(self.source)
        #: the robot's own URDF, as it names it
        self.source_urdf = self._find_urdf(yaml_name)
        self.prepared: PreparedUrdf = prepare_urdf(
            self.source_urdf, name=meta.name, package_paths=self.package_paths,
            collision_from_visual=meta.collision_from_visual,
            collision_box=meta.collision_box, robot_yaml=yaml_name)
        #: the URDF every engine, pinocchio and placo load
        self.urdf_path = self.prepared.path
        self._check(yaml_name)

    @cached_property
    def display_urdf_path(self) -> Path:
        """The URDF to show the robot with (its visuals; :func:`display_urdf`): what MCAP
        recordings attach. ``urdf_path`` is the one the engines load (no visuals)."""
        return display_urdf(self.source_urdf, name=self.meta.name)

    @property
    def package_paths(self) -> list[Path]:
        return [(self.root / p).resolve() for p in self.meta.package_paths]

    def _find_urdf(self, yaml_name: str) -> Path:
        ref = self.meta.urdf
        if isinstance(ref, str) or ref.file is not None:
            path = (self.root / (ref if isinstance(ref, str) else ref.file)).resolve()
            if not path.is_file():
                raise InputError.at(yaml_name, "urdf", f"no file {path}")
            return path
        folder = find_package(ref.package, package_roots(self.package_paths))
        if folder is None:
            raise InputError.at(yaml_name, "urdf.package", (
                f"package '{ref.package}' is not installed here (pip install it, or add its "
                "folder to package_paths)"))
        path = folder / ref.path
        if not path.is_file():
            raise InputError.at(yaml_name, "urdf.path", f"no {ref.path} in {folder}")
        return path

    @classmethod
    def from_yaml(cls, path: str | Path) -> Robot:
        path = Path(path)
        data = load_yaml(path, "robot.yaml")
        if not isinstance(data, dict):
            raise InputError.at(str(path), "-", "a robot.yaml is a mapping of keys to values")
        if "push" in data and "simulators" in data and "urdf" not in data:
            raise NotARobotFile.at(str(path), "-", (
                "this is a scenario, not a robot.yaml: run it with `fallbench run "
                f"{path}`; check-robot takes a robot's name or its robot.yaml"))
        try:
            meta = RobotMeta.model_validate(data)
        except ValidationError as exc:
            raise format_validation_error(str(path), exc,
                                          keys="`fallbench schema robot` lists the keys") from None
        return cls(meta, path.parent, path)

    # Checks against the URDF ---------------------------------------------------------
    def _check(self, where: str) -> None:
        meta, urdf = self.meta, self.urdf
        links = {link.name for link in urdf.links}
        actuated = set(self.joint_names)

        def bad(field: str, problem: str) -> InputError:
            return InputError.at(where, field, problem)

        for role, link in meta.roles.items():
            if link not in links:
                raise bad(f"roles.{role}", f"no link '{link}' in {self.source_urdf.name}"
                          + _suggest(link, links))
        self._check_distinct_roles(bad)
        for group, functions in meta.joints.items():
            for function, joint in functions.items():
                if joint not in actuated:
                    raise bad(f"joints.{group}.{function}", (
                        f"no actuated joint '{joint}' in {self.source_urdf.name}"
                        + _suggest(joint, actuated)))
        self._check_limb_chains(bad)
        for field in ("standing_posture_rad", "straight_arms_rad"):
            for joint, angle in getattr(meta, field).items():
                if joint not in actuated:
                    raise bad(f"{field}.{joint}", f"no actuated joint '{joint}' in "
                              f"{self.source_urdf.name}" + _suggest(joint, actuated))
                spec = urdf.joint(joint)
                if spec.type != "continuous" and spec.lower_rad < spec.upper_rad and not (
                        spec.lower_rad - LIMIT_TOL_RAD <= angle <= spec.upper_rad + LIMIT_TOL_RAD):
                    raise bad(f"{field}.{joint}", (
                        f"{angle:g} rad is outside the joint's limits in "
                        f"{self.source_urdf.name} ({spec.lower_rad:g} to {spec.upper_rad:g} "
                        "rad); give an angle within them"))
        for name in meta.gains:
            if name not in actuated and name not in meta.joints:
                raise bad(f"gains.{name}", "neither an actuated joint nor a joint group"
                          + _suggest(name, actuated | set(meta.joints)))
        for part in meta.protected_parts:
            if part not in meta.roles and part not in links:
                raise bad(f"protected_parts.{part}", "neither a role nor a link of "
                          f"{self.source_urdf.name}" + _suggest(part, links | set(meta.roles)))
        uncovered = [j for j in self.joint_names if self._gains_or_none(j) is None]
        if uncovered:
            raise bad("gains", f"no gains for joint(s) {', '.join(uncovered)}")
        grouped = {j for joints in meta.joints.values() for j in joints.values()}
        for i, group in enumerate(meta.equal_joints):
            unknown = [j for j in group if j not in grouped]
            if len(group) < 2 or unknown:
                raise bad(f"equal_joints[{i}]", "give two or more joints of `joints`"
                          + (f" (not in any group: {', '.join(unknown)})" if unknown else ""))
        mass = urdf.total_mass_kg
        if abs(mass - meta.total_mass_kg) > 1e-3 * mass:
            raise bad("total_mass_kg", (
                f"{meta.total_mass_kg:g} kg, but the URDF's links weigh {mass:.6g} kg (as every "
                "engine loads it); correct one of them"))

    def _check_distinct_roles(self, bad) -> None:
        """Each foot, hand and knee names a link of its own (a left and a right one apart,
        none of them the trunk, pelvis or head); the trunk and the pelvis may share one."""
        roles = self.meta.roles
        own = [r for r in ("left_foot", "right_foot", "left_hand", "right_hand",
                           "left_knee", "right_knee", "head") if r in roles]
        for i, role in enumerate(own):
            for other in [*own[:i], *(r for r in ("trunk", "pelvis") if r in roles)]:
                if roles[role] == roles[other]:
                    raise bad(f"roles.{role}", (
                        f"'{roles[role]}' is also roles.{other}: each foot, hand, knee and "
                        "the head name a link of their own"))
        for side, other in (("left", "right"), ("right", "left")):
            knee, foot = roles.get(f"{side}_knee"), roles.get(f"{other}_foot")
            if knee and foot and knee in self.urdf.ancestors(foot):
                raise bad(f"roles.{side}_knee", (
                    f"'{knee}' is on the {other} leg (above roles.{other}_foot '{foot}')"))

    def _check_limb_chains(self, bad) -> None:
        """The joints of ``<side>_leg`` and ``<side>_arm`` move that side's foot or hand
        (they lie above it, or below it: a wrist or finger joint past the hand's link).
        A joint of the other limb is silent otherwise: turning it moves nothing the
        controllers watch."""
        urdf, roles = self.urdf, self.meta.roles
        for group, functions in self.meta.joints.items():
            side, _, limb = group.partition("_")
            end_role = {"leg": f"{side}_foot", "arm": f"{side}_hand"}.get(limb)
            if side not in SIDES or end_role not in roles:
                continue
            end = roles[end_role]
            chain = {end, *urdf.ancestors(end)}
            below = set(urdf.subtree(end))
            off = {function: joint for function, joint in functions.items()
                   if urdf.joint(joint).child not in chain
                   and urdf.joint(joint).parent not in below}
            if off and len(off) == len(functions):
                raise bad(f"roles.{end_role}", (
                    f"'{end}' is moved by none of joints.{group} "
                    f"({', '.join(functions.values())}): name the {side} {limb}'s "
                    f"{'foot' if limb == 'leg' else 'hand'} link"))
            for function, joint in off.items():
                raise bad(f"joints.{group}.{function}", (
                    f"'{joint}' does not move roles.{end_role} '{end}' (it is not on the "
                    f"chain to it): name the {side} {limb}'s {function} joint"))

    # The URDF ------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.meta.name

    @property
    def total_mass_kg(self) -> float:
        return self.meta.total_mass_kg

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
        return list(dict.fromkeys([self.source, *self.prepared.inputs]))

    # Roles ---------------------------------------------------------------------------
    def link(self, role: str) -> str:
        """The URDF link that plays ``role``; a plain link name passes through."""
        return self.meta.roles.get(role, role)

    def role_links(self, role: str) -> tuple[str, ...]:
        """The links that make up ``role``: its link and what is rigidly attached to it
        (covers, sensors) or, for the hands, feet and head (:data:`EXTREMITY_ROLES`), its
        whole subtree (fingers, toes, cameras); another role's links are left out."""
        own = self.link(role)
        others = frozenset(self.link(r) for r in self.meta.roles) - {own}
        return tuple(self.urdf.subtree(own, rigid_only=role not in EXTREMITY_ROLES,
                                       stop=others))

    @cached_property
    def protected_parts(self) -> dict[str, tuple[tuple[str, ...], float]]:
        """part -> (its links, the force in N that counts as a hit), robot.yaml's
        ``protected_parts`` resolved: a role's links (:meth:`role_links`), a link with
        what is rigidly attached to it; the default force is
        :data:`DEFAULT_HIT_FRACTION_OF_WEIGHT` of the robot's weight."""
        default_N = DEFAULT_HIT_FRACTION_OF_WEIGHT * self.total_mass_kg * STANDARD_GRAVITY_MPS2
        return {part: (self.role_links(part), spec.hit_force_N or default_N)
                for part, spec in self.meta.protected_parts.items()}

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

    # Joints by function ----------------------------------------------------------------
    def group(self, name: str) -> list[str]:
        """The joints of a group (``left_leg``, ...), in the order robot.yaml gives them."""
        return list(self.meta.joints.get(name, {}).values())

    def joint(self, group: str, function: str) -> str | None:
        """The joint of ``function`` in ``group`` (``joint("left_arm", "elbow")``)."""
        return self.meta.joints.get(group, {}).get(function)

    def sign(self, group: str, function: str) -> int | None:
        """The sign of the joint angle that makes ``function``'s motion (see
        :data:`FUNCTIONS`), for the side of ``group``; None if robot.yaml does not say."""
        value = self.meta.signs.get(self.sign_key(group, function))
        if isinstance(value, dict):
            side = next((s for s in SIDES if group.startswith(s)), None)
            return value.get(side) if side else None
        return value

    @property
    def base_quat_xyzw(self) -> tuple[float, float, float, float]:
        """The standing root link's orientation in the world (``base_yaw_deg`` about z)."""
        half = math.radians(self.meta.base_yaw_deg) / 2
        return (0.0, 0.0, math.sin(half), math.cos(half))

    @staticmethod
    def sign_key(group: str, function: str) -> str:
        """The ``signs`` entry of a group's function: the waist's ``pitch`` is
        ``waist_pitch`` and the head's ``head_pitch`` (:data:`FUNCTIONS`), a leg's
        ``knee`` is ``knee``."""
        if group in ("waist", "head") and function in ("pitch", "roll", "yaw"):
            return f"{group}_{function}"
        return function

    def missing(self, needs: tuple[tuple[str, str], ...]) -> list[str]:
        """Of ``(group, function)`` pairs, those robot.yaml gives no joint or no sign."""
        out = []
        for group, function in needs:
            if self.joint(group, function) is None:
                out.append(f"joints.{group}.{function}")
            elif self.sign(group, function) is None:
                out.append(f"signs.{self.sign_key(group, function)}")
        return out

    def straight_arm(self, joint: str) -> float:
        """The angle of an arm joint with the arm hanging straight down."""
        return float(self.meta.straight_arms_rad.get(joint, 0.0))

    def controller_defaults(self, controller: str) -> dict[str, Any]:
        """This robot's default parameters of ``controller`` (robot.yaml ``controllers``)."""
        return dict(self.meta.controllers.get(controller, {}))

    def standing_posture(self) -> dict[str, float]:
        return {j: float(self.meta.standing_posture_rad.get(j, 0.0)) for j in self.joint_names}

    def _gains_or_none(self, joint: str) -> Gains | None:
        if joint in self.meta.gains:
            return self.meta.gains[joint]
        for group, functions in self.meta.joints.items():
            if joint in functions.values() and group in self.meta.gains:
                return self.meta.gains[group]
        return None

    def gains(self, joint: str) -> Gains:
        found = self._gains_or_none(joint)
        if found is None:
            raise InputError.at(str(self.source), "gains", f"no gains for joint '{joint}'")
        return found
