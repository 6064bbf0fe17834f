"""One URDF for every engine: an outside robot's URDF made to load alike everywhere.

Engines read the same URDF differently (see docs/engines.md): ``package://`` URIs,
mesh formats, links without ``<inertial>``, zero or invalid inertias, joint friction,
``<mimic>``. :func:`prepare_urdf` reads a robot's URDF once and, where it needs to,
writes a normalised copy (in the cache folder, :func:`cache_root`) that MuJoCo,
PyBullet, DART, pinocchio and placo then all load. Every change is reported
(:class:`Fix`); what cannot be made safe is refused with one ``FILE: FIELD: problem``
line naming the link or joint.

What it does:

- ``package://NAME/...`` and relative mesh paths are resolved (:mod:`fallbench.core.packages`);
- every collision mesh (STL, OBJ, PLY, OFF; COLLADA ``.dae`` with ``pycollada``) is
  replaced by its **convex hull**, written as an STL with the URDF ``scale`` baked in: the
  same convex shape on every engine (MuJoCo and PyBullet would take the hull
  themselves, DART's Bullet detector would keep the concave mesh). A COLLADA file's
  declared ``<up_axis>`` is honoured: ``Y_UP`` and ``X_UP`` vertices are turned z up
  (:data:`UP_AXIS_TO_Z`; the iCub's Y_UP collision meshes lie 90 deg off their limbs
  when read as written, as rviz and coal do), ``Z_UP`` ones are used as written (turning
  a Z_UP file to Y up, as Assimp does, puts Romeo's geometry 0.28 m off);
- ``collision_from_visual`` links get their visual meshes as collision: their convex
  hulls (``hull``), or one box around them, aligned with the link (``box``); for a hand
  or a foot whose URDF gives it no real collision;
- ``collision_box`` links collide as one box around their own collision geometry,
  aligned with the link: a flat sole, on which every engine stands alike (Bullet's
  convex-mesh-on-plane contact adds one point per step, and a robot on mesh soles rocks
  and drifts on PyBullet);
- a link without ``<inertial>``, or with zero mass, on a fixed joint (a sensor frame)
  gets a negligible one (:data:`MIN_MASS_KG`): PyBullet and DART would give it 1 kg,
  MuJoCo and pinocchio 0. A moving link without mass is refused, as is a massless root
  that has a moving child (PyBullet would bolt it in place);
- an inertia that is not positive definite, or breaks the triangle inequality, is
  replaced by that of a solid box of the link's mass and collision size;
- joint ``<dynamics friction>`` is removed (MuJoCo applies it as frictionloss, DART and
  PyBullet here do not); ``<dynamics damping>`` is kept (every engine applies it);
- ``<mimic>`` on a fixed joint is dropped (every engine ignores it); on a moving joint it
  is refused (the engines disagree: a constraint, nothing, an actuator);
- an actuated joint without a positive effort limit is refused (MuJoCo would clamp its
  torque to 0);
- ``<visual>`` elements are dropped from the copy (the engines do not need them).

A URDF that needs none of this is used as it is.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fallbench.core.packages import package_roots, resolve_uri
from fallbench.errors import InputError
from fallbench.fileio import atomic_write_bytes

PREP_VERSION = 2  # bump when the normalisation changes: the cached copies are rebuilt
MIN_MASS_KG = 1e-5  # kg, what a massless sensor frame gets
MIN_INERTIA_KGM2 = 1e-10  # kg m^2
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".dae")
GEOMETRIES = ("box", "cylinder", "sphere", "mesh")  # URDF's collision shapes


@dataclass(frozen=True)
class Fix:
    """One change made to the URDF, and why."""

    where: str  # "link imu_in_torso", "joint arm_left_1_joint"
    problem: str
    action: str

    def __str__(self) -> str:
        return f"{self.where}: {self.problem}; {self.action}"


@dataclass
class PreparedUrdf:
    path: Path  # the URDF every engine loads
    source: Path  # the robot's own URDF
    fixes: list[Fix] = field(default_factory=list)
    inputs: list[Path] = field(default_factory=list)  # every file read (URDF, meshes)

    @property
    def changed(self) -> bool:
        return self.path != self.source


def cache_root() -> Path:
    """Where normalised URDFs are kept: ``FALLBENCH_CACHE``, else ``~/.cache/fallbench``."""
    env = os.environ.get("FALLBENCH_CACHE")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return (base if env else base / "fallbench") / "urdf"


def _floats(text: str | None, n: int, default: float = 0.0) -> np.ndarray:
    if not text:
        return np.full(n, default)
    values = [float(x) for x in text.split()]
    if len(values) != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return np.array(values)


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


class _Preparer:
    def __init__(self, source: Path, package_paths, collision_from_visual, robot_yaml: str,
                 collision_box=()):
        self.source = Path(source)
        self.boxes = list(collision_box)  # links that collide as a box around their own
        self.base = self.source.parent
        self.roots = package_roots(package_paths)
        #: link -> "hull" | "box"
        self.from_visual = (dict(collision_from_visual) if isinstance(collision_from_visual, dict)
                            else dict.fromkeys(collision_from_visual, "hull"))
        self.robot_yaml = robot_yaml
        self.fixes: list[Fix] = []
        self.inputs: list[Path] = [self.source]
        self.meshes: list[tuple[str, Path, np.ndarray, ET.Element]] = []  # to hull

    def bad(self, where: str, problem: str) -> InputError:
        return InputError.at(str(self.source), where, problem)

    # The URDF ------------------------------------------------------------------------
    def analyse(self) -> bool:
        """Read and normalise the URDF in memory; True if it needs a copy."""
        try:
            tree = ET.parse(self.source)
        except ET.ParseError as exc:
            raise self.bad("-", f"not a valid URDF (XML: {exc})") from None
        except OSError as exc:
            raise self.bad("-", f"cannot read ({exc.strerror})") from None
        root = tree.getroot()
        if root.tag != "robot":
            raise self.bad("-", f"the root element is <{root.tag}>, not <robot>")
        links = {el.get("name"): el for el in root.findall("link")}
        for key, names in (("collision_from_visual", self.from_visual),
                           ("collision_box", self.boxes)):
            unknown = sorted(set(names) - set(links))
            if unknown:
                raise InputError.at(self.robot_yaml, key, f"no link {', '.join(unknown)} in "
                                    f"{self.source.name}" + _close(unknown[0], links))
        both = sorted(set(self.from_visual) & set(self.boxes))
        if both:
            raise InputError.at(self.robot_yaml, "collision_box", (
                f"{', '.join(both)} also in collision_from_visual: give a link one of them"))
        joints = root.findall("joint")
        parent_joint = {j.find("child").get("link"): j for j in joints
                        if j.find("child") is not None}
        changed = False
        for name, link in links.items():
            changed |= self._collisions(name, link)
        for name, link in links.items():
            joint = parent_joint.get(name)
            fixed = joint is None or joint.get("type") == "fixed"
            changed |= self._inertial(name, link, fixed, joint is None, links, parent_joint)
        for joint in joints:
            changed |= self._joint(joint)
        if self.meshes:
            self.fixes.append(Fix("collision meshes", f"{len(self.meshes)} mesh(es)",
                                  "each replaced by its convex hull (the same shape on every "
                                  "engine)"))
        self.root = root
        return changed

    def write(self, out_dir: Path, target: Path) -> None:
        """The normalised copy and its hulls, in ``out_dir``."""
        root = self.root
        for link in root.findall("link"):
            for visual in link.findall("visual"):
                link.remove(visual)
        for material in root.findall("material"):
            root.remove(material)
        for tag, path, scale, mesh in self.meshes:
            hull = convex_hull(path, scale, self.source, tag)
            hull_path = out_dir / f"{tag}.stl"
            atomic_write_bytes(hull_path, hull)
            mesh.set("filename", str(hull_path))
            mesh.attrib.pop("scale", None)
        atomic_write_bytes(target, ET.tostring(root, encoding="utf-8", xml_declaration=True))

    def _collisions(self, name: str, link: ET.Element) -> bool:
        changed = False
        if name in self.from_visual:
            for collision in link.findall("collision"):
                link.remove(collision)
            if self.from_visual[name] == "box":
                self._box_from_visual(name, link)
            else:
                for visual in link.findall("visual"):
                    collision = ET.SubElement(link, "collision")
                    for child in visual:
                        if child.tag in ("origin", "geometry"):
                            collision.append(child)
            self.fixes.append(Fix(f"link {name}", "collision_from_visual in robot.yaml",
                                  f"its visual geometry collides ({self.from_visual[name]})"))
            changed = True
        if name in self.boxes:
            self._box_around(name, link, "collision")
            self.fixes.append(Fix(f"link {name}", "collision_box in robot.yaml",
                                  "its collision geometry replaced by one box around it"))
            return True
        for k, collision in enumerate(link.findall("collision")):
            where = f"links.{name}.collision[{k}]"
            shapes = [child.tag for child in collision.findall("geometry/*")]
            if len(shapes) != 1 or shapes[0] not in GEOMETRIES:
                raise self.bad(where, (
                    f"unsupported geometry <{'>, <'.join(shapes) or 'nothing'}> (a collision "
                    f"is one of {', '.join(GEOMETRIES)}; a mesh can be "
                    f"{', '.join(MESH_SUFFIXES)})"))
            mesh = collision.find("geometry/mesh")
            if mesh is None:
                continue
            uri = mesh.get("filename", "")
            path = resolve_uri(uri, self.base, self.roots)
            if path is None:
                package = uri[len("package://"):].split("/")[0]
                raise self.bad(where, (
                    f"package '{package}' of {uri} is not installed here: install it, or add "
                    f"its folder to package_paths in {Path(self.robot_yaml).name}"))
            if not path.is_file():
                raise self.bad(where, f"mesh file not found: {uri} ({path})")
            if path.suffix.lower() not in MESH_SUFFIXES:
                raise self.bad(where, (
                    f"unsupported mesh format {path.suffix!r} ({uri}); use "
                    f"{', '.join(MESH_SUFFIXES)}"))
            try:
                scale = _floats(mesh.get("scale"), 3, 1.0)
            except ValueError as exc:
                raise self.bad(where, f"scale: {exc}") from None
            up = collada_up_axis(path)
            if up not in (None, "Z_UP"):
                self.fixes.append(Fix(f"link {name}", f"{path.name} declares <up_axis>{up}",
                                      "its vertices are turned z up, as COLLADA says (rviz "
                                      "and coal read them as written)"))
            self.meshes.append((f"{name}_{k}", path, scale, mesh))
            self.inputs.append(path)
            changed = True
        return changed

    def _box_from_visual(self, name: str, link: ET.Element) -> None:
        """One box collision around the link's visual meshes, aligned with the link."""
        self._box_around(name, link, "visual")

    def _box_around(self, name: str, link: ET.Element, kind: str) -> None:
        """Replace ``link``'s collisions by one box, aligned with the link, around its
        ``kind`` ("visual" meshes, or "collision" meshes and shapes)."""
        points = self._geometry_points(name, link, kind)
        key = "collision_from_visual" if kind == "visual" else "collision_box"
        if not points:
            raise InputError.at(self.robot_yaml, f"{key}.{name}",
                                f"link {name} has no {kind} geometry to make a box of")
        for collision in link.findall("collision"):
            link.remove(collision)
        pts = np.concatenate(points)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        collision = ET.SubElement(link, "collision")
        ET.SubElement(collision, "origin", xyz=" ".join(f"{v:.6g}" for v in (lo + hi) / 2),
                      rpy="0 0 0")
        ET.SubElement(ET.SubElement(collision, "geometry"), "box",
                      size=" ".join(f"{v:.6g}" for v in hi - lo))

    def _inertial(self, name, link, fixed: bool, is_root: bool, links, parent_joint) -> bool:
        inertial = link.find("inertial")
        mass_el = inertial.find("mass") if inertial is not None else None
        mass = float(mass_el.get("value", 0.0)) if mass_el is not None else 0.0
        where = f"links.{name}.inertial"
        if mass <= 0.0:
            moving_child = any(j.get("type") != "fixed" and j.find("parent").get("link") == name
                               for j in parent_joint.values())
            if not fixed:
                raise self.bad(where, (
                    "a moving link without mass (the engines refuse or explode on it): give "
                    "it an <inertial>, or make its joint fixed"))
            if is_root and moving_child:
                raise self.bad(where, (
                    "the root link has no mass (PyBullet would bolt the robot in place): "
                    "give it an <inertial>"))
            problem = "no <inertial>" if inertial is None else "zero mass"
            if inertial is not None:
                link.remove(inertial)
            link.insert(0, _inertial_element(MIN_MASS_KG, np.full(3, MIN_INERTIA_KGM2)))
            self.fixes.append(Fix(f"link {name}", problem + " (PyBullet and DART would give it "
                                  "1 kg, MuJoCo and pinocchio 0)",
                                  f"given {MIN_MASS_KG * 1e3:g} g"))
            return True
        inertia = inertial.find("inertia")
        values = {k: float(inertia.get(k, 0.0)) if inertia is not None else 0.0
                  for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        matrix = np.array([[values["ixx"], values["ixy"], values["ixz"]],
                           [values["ixy"], values["iyy"], values["iyz"]],
                           [values["ixz"], values["iyz"], values["izz"]]])
        eig = np.sort(np.linalg.eigvalsh(matrix))
        scale = max(float(eig[-1]), MIN_INERTIA_KGM2)
        valid = eig[0] > 1e-9 * scale and eig[0] > 0 and eig[0] + eig[1] >= eig[2] * (1 - 1e-6)
        if valid:
            return False
        diag = _box_inertia(mass, self._size(name, link))
        inertia_el = inertial.find("inertia")
        if inertia_el is None:
            inertia_el = ET.SubElement(inertial, "inertia")
        for key, value in zip(("ixx", "iyy", "izz"), diag):
            inertia_el.set(key, repr(float(value)))
        for key in ("ixy", "ixz", "iyz"):
            inertia_el.set(key, "0")
        origin = inertial.find("origin")
        if origin is not None:
            origin.set("rpy", "0 0 0")
        self.fixes.append(Fix(f"link {name}", f"invalid inertia (eigenvalues {eig.round(9)})",
                              f"the inertia of a solid box of its mass ({mass:g} kg) and "
                              "collision size"))
        return True

    def _size(self, name: str, link: ET.Element) -> np.ndarray:
        """The extent, in the link frame, of a link's collision geometry, meshes included
        (a 4 cm cube if it has none)."""
        points = self._geometry_points(name, link, "collision")
        if not points:
            return np.full(3, 0.04)
        pts = np.concatenate(points)
        return pts.max(axis=0) - pts.min(axis=0)

    def _geometry_points(self, name: str, link: ET.Element, kind: str) -> list[np.ndarray]:
        """Points, in the link frame, whose bounding box is that of the link's ``kind``
        geometry ("visual": its meshes; "collision": its meshes and shapes)."""
        points = []
        for k, element in enumerate(link.findall(kind)):
            geometry = element.find("geometry")
            shape = geometry[0] if geometry is not None and len(geometry) else None
            if shape is None or (kind == "visual" and shape.tag != "mesh"):
                continue
            where = f"links.{name}.{kind}[{k}]"
            if shape.tag not in GEOMETRIES:
                raise self.bad(where, f"unsupported geometry <{shape.tag}> (one of "
                               f"{', '.join(GEOMETRIES)})")
            try:
                if shape.tag == "mesh":
                    uri = shape.get("filename", "")
                    path = resolve_uri(uri, self.base, self.roots)
                    if path is None or not path.is_file():
                        raise self.bad(where, f"mesh file not found: {uri}")
                    self.inputs.append(path)
                    vertices = mesh_vertices(path, _floats(shape.get("scale"), 3, 1.0),
                                             self.source, where)
                else:
                    vertices = _shape_corners(shape)
                origin = element.find("origin")
                xyz = _floats(origin.get("xyz") if origin is not None else None, 3)
                rpy = _floats(origin.get("rpy") if origin is not None else None, 3)
            except (TypeError, ValueError) as exc:
                raise self.bad(where, f"bad geometry or origin: {exc}") from None
            points.append(vertices @ _rpy_matrix(rpy).T + xyz)
        return points

    def _joint(self, joint: ET.Element) -> bool:
        name, kind = joint.get("name"), joint.get("type")
        changed = False
        mimic = joint.find("mimic")
        if mimic is not None:
            if kind != "fixed":
                raise self.bad(f"joints.{name}.mimic", (
                    "a moving joint with <mimic> (MuJoCo makes it a constraint, PyBullet "
                    "ignores it, DART an actuator): remove the mimic and declare the coupling "
                    "as equal_joints in robot.yaml, or fix the joint"))
            joint.remove(mimic)
            self.fixes.append(Fix(f"joint {name}", "<mimic> on a fixed joint", "dropped "
                                  "(every engine ignores it)"))
            changed = True
        dynamics = joint.find("dynamics")
        if dynamics is not None and float(dynamics.get("friction", 0.0) or 0.0) != 0.0:
            friction = dynamics.attrib.pop("friction")
            self.fixes.append(Fix(f"joint {name}", f"<dynamics friction={friction}> (MuJoCo "
                                  "applies it as frictionloss, DART and PyBullet here do not)",
                                  "removed, so every engine has none"))
            changed = True
        if kind in ("revolute", "continuous", "prismatic"):
            limit = joint.find("limit")
            effort = float(limit.get("effort", 0.0)) if limit is not None else 0.0
            if not effort > 0:
                raise self.bad(f"joints.{name}.limit.effort", (
                    "an actuated joint needs a positive effort limit (N m): MuJoCo would "
                    "clamp its torque to 0"))
        return changed


def _inertial_element(mass: float, diag: np.ndarray) -> ET.Element:
    inertial = ET.Element("inertial")
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=repr(float(mass)))
    ET.SubElement(inertial, "inertia", ixx=repr(float(diag[0])), ixy="0", ixz="0",
                  iyy=repr(float(diag[1])), iyz="0", izz=repr(float(diag[2])))
    return inertial


def _shape_corners(shape: ET.Element) -> np.ndarray:
    """Points whose bounding box is that of a URDF box, cylinder (along z) or sphere."""
    if shape.tag == "box":
        half = _floats(shape.get("size"), 3) / 2
    elif shape.tag == "cylinder":
        r = float(shape.get("radius"))
        half = np.array([r, r, float(shape.get("length")) / 2])
    else:
        half = np.full(3, float(shape.get("radius")))
    return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half


def _close(name: str, known) -> str:
    import difflib

    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


def collada_up_axis(path: Path) -> str | None:
    """The ``<up_axis>`` a COLLADA file declares (None: not COLLADA, or none declared)."""
    if path.suffix.lower() != ".dae":
        return None
    with path.open("rb") as f:
        head = f.read(8192).decode("utf-8", "replace")
    start = head.find("<up_axis>")
    end = head.find("</up_axis>", start)
    return head[start + len("<up_axis>"):end].strip() if 0 <= start < end else None


def _box_inertia(mass: float, size: np.ndarray) -> np.ndarray:
    x, y, z = np.maximum(size, 1e-3)
    return mass / 12.0 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])


#: COLLADA's up axes, to URDF's z up (COLLADA 1.4: Y_UP has x right, y up; X_UP has
#: -y right, x up): the rotation applied to the vertices of a file that declares one
UP_AXIS_TO_Z = {
    "Z_UP": np.eye(3),
    "Y_UP": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
    "X_UP": np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]]),
}


def mesh_vertices(path: Path, scale: np.ndarray, urdf: Path, where: str) -> np.ndarray:
    """A mesh file's vertices (n, 3) in the URDF link frame: a COLLADA file's declared
    up axis honoured (:data:`UP_AXIS_TO_Z`), then the URDF ``scale``."""
    import trimesh

    if path.suffix.lower() == ".dae":
        try:
            import collada  # noqa: F401 - trimesh's COLLADA reader
        except ImportError:
            raise InputError.at(str(urdf), where, (
                f"{path.name} is COLLADA (.dae), which needs pycollada: pip install "
                "'fallbench[meshes]'")) from None
    try:
        mesh = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad mesh file
        raise InputError.at(str(urdf), where, f"cannot read mesh {path.name}: {exc}") from None
    vertices = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), float)
    up = collada_up_axis(path)
    if up is not None:
        if up not in UP_AXIS_TO_Z:
            raise InputError.at(str(urdf), where, f"{path.name}: unknown <up_axis>{up}")
        vertices = vertices @ UP_AXIS_TO_Z[up].T
    vertices = vertices * scale
    if len(vertices) < 4 or not np.all(np.isfinite(vertices)):
        raise InputError.at(str(urdf), where, f"mesh {path.name} has no usable vertices")
    return vertices


def convex_hull(path: Path, scale: np.ndarray, urdf: Path, tag: str) -> bytes:
    """The binary STL of the convex hull of a mesh file (up axis and ``scale`` applied)."""
    import trimesh

    where = f"links.{tag.rsplit('_', 1)[0]}.collision"
    vertices = mesh_vertices(path, scale, urdf, where)
    centred = vertices - vertices.mean(axis=0)
    axes = np.linalg.svd(centred, full_matrices=False)[2]
    extent = np.ptp(centred @ axes.T, axis=0)  # along its principal axes, largest first
    if extent[-1] <= 1e-6 * max(extent[0], 1e-12):
        raise InputError.at(str(urdf), where, (
            f"mesh {path.name} is flat ({extent[0]:.3g} m across, {extent[-1]:.2g} m thick): "
            "a collision needs a volume; give the link `collision_box` (or "
            "`collision_from_visual`) in robot.yaml"))
    try:
        hull = trimesh.Trimesh(vertices=vertices).convex_hull
    except Exception as exc:  # noqa: BLE001 - qhull on a flat or degenerate mesh
        raise InputError.at(str(urdf), where, (
            f"mesh {path.name} has no convex hull (flat or degenerate): {exc}")) from None
    return hull.export(file_type="stl")


def _digest(paths: list[Path], extra: str) -> str:
    h = hashlib.sha256(f"{PREP_VERSION}:{extra}".encode())
    for path in paths:
        st = path.stat()
        h.update(f"{path}:{st.st_size}:{st.st_mtime_ns}".encode())
    return h.hexdigest()[:16]


def display_urdf(source: Path, *, name: str) -> Path:
    """The URDF to show the robot with (MCAP recordings, Foxglove): the robot's own, with
    its visuals, and its relative or bare mesh paths made ``file://`` URIs so that a
    viewer finds them from anywhere; ``package://`` URIs are kept (Foxglove resolves
    them from its ROS package path). The source itself when nothing needs rewriting."""
    tree = ET.parse(source)
    base = Path(source).parent
    changed = False
    for mesh in tree.getroot().iter("mesh"):
        uri = mesh.get("filename", "")
        if uri and "://" not in uri:
            mesh.set("filename", "file://" + str((base / uri).resolve()))
            changed = True
    if not changed:
        return Path(source)
    text = ET.tostring(tree.getroot(), encoding="unicode")
    key = hashlib.sha256(f"{source}:{text}".encode()).hexdigest()[:16]
    target = cache_root() / f"{name}-display-{key}" / f"{name}.urdf"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(target, text.encode())
    return target


def prepare_urdf(source: Path, *, name: str, package_paths=(), collision_from_visual=(),
                 collision_box=(), robot_yaml: str = "robot.yaml") -> PreparedUrdf:
    """The URDF every engine loads for this robot (see the module docstring)."""
    prep = _Preparer(source, package_paths, collision_from_visual, robot_yaml, collision_box)
    if not prep.analyse():
        return PreparedUrdf(Path(source), Path(source), prep.fixes, prep.inputs)
    key = _digest(prep.inputs, f"{sorted(prep.from_visual.items())}{sorted(prep.boxes)}")
    out_dir = cache_root() / f"{name}-{key}"
    target = out_dir / f"{name}.urdf"
    if not target.is_file():
        out_dir.mkdir(parents=True, exist_ok=True)
        prep.write(out_dir, target)
    return PreparedUrdf(target, Path(source), prep.fixes, prep.inputs)
