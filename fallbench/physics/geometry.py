"""Collision-shape geometry from the URDF: boxes, cylinders, spheres and meshes (the
convex hulls :mod:`fallbench.core.description` writes)."""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np
import pinocchio as pin

from fallbench.core.urdf import UrdfCollision, parse_urdf

_BOX_CORNERS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))


def shape_lowest_point(shape: UrdfCollision, T_W_link: pin.SE3) -> np.ndarray:
    """World position of the lowest point of one collision shape."""
    R = T_W_link.rotation @ pin.rpy.rpyToMatrix(*shape.rpy)
    c = T_W_link.act(np.array(shape.xyz))
    if shape.kind == "sphere":
        return c - np.array([0.0, 0.0, shape.size[0]])
    if shape.kind == "box":
        corners = (_BOX_CORNERS * (np.array(shape.size) / 2)) @ R.T
        return c + corners[np.argmin(corners[:, 2])]
    if shape.kind == "cylinder":
        r, h = shape.size
        axis = R[:, 2] if R[2, 2] <= 0 else -R[:, 2]  # the axis end that points down
        radial = np.array([0.0, 0.0, -1.0]) - axis * (-axis[2])  # -z minus its axial part
        norm = np.linalg.norm(radial)
        radial = radial / norm * r if norm > 1e-9 else np.zeros(3)
        return c + axis * h / 2 + radial
    if shape.kind == "mesh":
        points = (mesh_vertices(shape.filename) * np.array(shape.scale)) @ R.T + c
        return points[np.argmin(points[:, 2])]
    raise ValueError(f"unsupported collision shape '{shape.kind}' (use box, cylinder, sphere, "
                     "mesh)")


@lru_cache(maxsize=512)
def mesh_vertices(filename: str) -> np.ndarray:
    """The vertices of a mesh file (its convex hull's, for the hulls fallbench writes)."""
    import trimesh

    mesh = trimesh.load(filename, force="mesh", process=False)
    return np.asarray(mesh.convex_hull.vertices if len(mesh.vertices) > 64 else mesh.vertices,
                      float)


def link_lowest_point(kin, link_index: int) -> np.ndarray:
    """Lowest collision point of a link, using the frame placements already in ``kin.data``."""
    urdf_link = parse_urdf(kin.robot.urdf_path).links[link_index]
    T = kin.data.oMf[kin.frame_ids[link_index]]
    points = [shape_lowest_point(s, T) for s in urdf_link.collisions]
    return min(points, key=lambda p: p[2]) if points else T.translation.copy()


def lowest_point_z(kin, q: np.ndarray) -> float:
    """Lowest collision point of the whole robot at configuration ``q``."""
    pin.framesForwardKinematics(kin.model, kin.data, q)
    return float(min(link_lowest_point(kin, i)[2] for i in range(len(kin.frame_ids))))
