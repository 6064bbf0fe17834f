"""A humanoid that fallbench does not ship, built the way a researcher's package looks.

:func:`build_outside_robot` writes a ROS-style package (``pkgs/my_humanoid/urdf/`` and
``meshes/``) whose URDF names its meshes with ``package://``: the full-size robot's
geometry, but every collision shape an STL mesh, plus an IMU mount link without an
``<inertial>`` (a sensor frame). Beside it, ``my_humanoid/robot.yaml`` says what the
parts mean, following docs/robots.md. ``mutate`` edits either file before it is
written, to make the bad inputs a user makes.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
PACKAGE = "my_humanoid"


def _mesh(shape: ET.Element):
    import trimesh

    if shape.tag == "box":
        return trimesh.creation.box(extents=[float(x) for x in shape.get("size").split()])
    if shape.tag == "cylinder":
        return trimesh.creation.cylinder(radius=float(shape.get("radius")),
                                         height=float(shape.get("length")), sections=32)
    return trimesh.creation.icosphere(subdivisions=2, radius=float(shape.get("radius")))


def _turn_root(urdf: ET.Element) -> None:
    """Turn everything attached to the root link 180 deg about z, in the root's frame."""
    from scipy.spatial.transform import Rotation

    children = {j.find("child").get("link") for j in urdf.findall("joint")}
    root = next(x.get("name") for x in urdf.findall("link") if x.get("name") not in children)
    turn = Rotation.from_euler("z", np.pi)
    elements = [el for link in urdf.findall("link") if link.get("name") == root
                for el in link if el.tag in ("inertial", "visual", "collision")]
    elements += [j for j in urdf.findall("joint") if j.find("parent").get("link") == root]
    for el in elements:
        origin = el.find("origin")
        if origin is None:
            origin = ET.SubElement(el, "origin", xyz="0 0 0", rpy="0 0 0")
        xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
        rot = turn * Rotation.from_euler("xyz", rpy)
        origin.set("xyz", " ".join(f"{v:.12g}" for v in turn.apply(xyz)))
        origin.set("rpy", " ".join(f"{v:.12g}" for v in rot.as_euler("xyz")))


def collada(mesh, up_axis: str = "Y_UP") -> str:
    """A minimal COLLADA document holding ``mesh`` (what Blender or SolidWorks export)."""
    pos = " ".join(f"{v:.9g}" for v in np.asarray(mesh.vertices).ravel())
    tri = " ".join(str(i) for i in np.asarray(mesh.faces).ravel())
    n = len(mesh.vertices)
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>{up_axis}</up_axis></asset>
  <library_geometries><geometry id="g" name="g"><mesh>
    <source id="g-pos"><float_array id="g-pos-array" count="{3 * n}">{pos}</float_array>
      <technique_common><accessor source="#g-pos-array" count="{n}" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/>
        <param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
    <triangles count="{len(mesh.faces)}"><input semantic="VERTEX" source="#g-vtx"
      offset="0"/><p>{tri}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n" name="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


def build_outside_robot(root: Path, *, mutate_urdf: Callable[[ET.Element, Path], None]
                        | None = None, mutate_yaml: Callable[[dict], None] | None = None,
                        dae_link: str | None = None, up_axis: str = "Y_UP",
                        facing_backward: bool = False) -> Path:
    """Write the package and robot.yaml under ``root``; return the robot.yaml path.

    ``dae_link``: that link's first collision mesh is written as COLLADA instead of STL,
    declaring ``up_axis`` and its vertices turned so that, read that way, they are the
    full-size robot's geometry. ``facing_backward``: the root link's x axis points
    backward (the root's contents and its child joints turned 180 deg about z), declared
    by ``base_yaw_deg: 180`` in robot.yaml."""
    pkg = root / "pkgs" / PACKAGE
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    tree = ET.parse(ROBOTS / "fullsize" / "fullsize.urdf")
    urdf = tree.getroot()
    urdf.set("name", PACKAGE)
    for link in urdf.findall("link"):
        for k, collision in enumerate(link.findall("collision")):
            geometry = collision.find("geometry")
            shape = geometry[0]
            mesh = _mesh(shape)
            name = f"{link.get('name')}_{k}"
            if link.get("name") == dae_link and k == 0:
                from fallbench.core.description import UP_AXIS_TO_Z

                turned = mesh.copy()
                turned.vertices = turned.vertices @ UP_AXIS_TO_Z[up_axis]  # z up -> file's
                (pkg / "meshes" / f"{name}.dae").write_text(collada(turned, up_axis))
                filename = f"package://{PACKAGE}/meshes/{name}.dae"
            else:
                mesh.export(pkg / "meshes" / f"{name}.stl")
                filename = f"package://{PACKAGE}/meshes/{name}.stl"
            geometry.remove(shape)
            ET.SubElement(geometry, "mesh", filename=filename)
    if facing_backward:
        _turn_root(urdf)
    # A sensor frame without <inertial> on the torso: PyBullet and DART would give it 1 kg.
    ET.SubElement(urdf, "link", name="imu_mount")
    joint = ET.SubElement(urdf, "joint", name="imu_mount_joint", type="fixed")
    ET.SubElement(joint, "parent", link="torso")
    ET.SubElement(joint, "child", link="imu_mount")
    ET.SubElement(joint, "origin", xyz="0 0 0.2", rpy="0 0 0")
    if mutate_urdf is not None:
        mutate_urdf(urdf, pkg)
    tree.write(pkg / "urdf" / f"{PACKAGE}.urdf", encoding="unicode")

    meta = yaml.safe_load((ROBOTS / "fullsize" / "robot.yaml").read_text())
    meta = copy.deepcopy(meta)
    meta.update(name=PACKAGE, description="an outside humanoid with mesh collisions",
                urdf={"package": PACKAGE, "path": f"urdf/{PACKAGE}.urdf"},
                package_paths=["../pkgs"])
    meta["roles"]["imu"] = "imu_mount"
    if facing_backward:
        meta["base_yaw_deg"] = 180.0
    # Mesh soles made flat boxes (docs/robots.md: on PyBullet a robot rocks on convex meshes)
    meta["collision_box"] = ["l_foot", "r_foot"]
    if mutate_yaml is not None:
        mutate_yaml(meta)
    folder = root / PACKAGE
    folder.mkdir()
    (folder / "robot.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
    return folder / "robot.yaml"
