"""Forward kinematics of a whole recording at once: every step in one pass per joint.

:meth:`Kinematics.derive` needs, at every step of an episode, the CoM and its velocity,
the full kinetic energy and the IMU link's orientation and velocity. Four pinocchio
calls per step in a Python loop cost as much as the simulation itself; here the same
quantities come from one sweep over the kinematic tree, each joint's transform and
velocity computed for all steps with numpy. The model is pinocchio's (the one model
every engine's results are read with), so the numbers are the same as pinocchio's to
rounding (``tests/test_batch_kinematics.py`` compares them).

Supported joints: the free-flyer root, revolute (about x, y, z or any axis) and
prismatic; any other joint type (continuous, spherical, ...) makes :func:`batch_model`
return None, and :meth:`Kinematics.derive` then uses pinocchio step by step.

Conventions are pinocchio's: ``q`` holds the root position, its quaternion (x, y, z,
w), then the joint coordinates; ``v`` the root's linear and angular velocity in the
root frame, then the joint rates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class _Joint:
    parent: int  # index into the joint list (-1: the root)
    R: np.ndarray  # (3, 3) placement in the parent joint's frame
    p: np.ndarray  # (3,)
    axis: np.ndarray  # (3,) unit axis in the joint's own frame
    revolute: bool
    iq: int  # index of its coordinate in q
    iv: int  # index of its rate in v


@dataclass(frozen=True)
class BatchModel:
    """The kinematic tree of a pinocchio model with a free-flyer root, as arrays."""

    joints: tuple[_Joint, ...]  # index 0 is the root
    mass: np.ndarray  # (nj,) each joint body's mass
    lever: np.ndarray  # (nj, 3) its CoM in the joint frame
    inertia: np.ndarray  # (nj, 3, 3) its rotational inertia about its CoM, joint frame
    total_mass: float


def batch_model(model) -> BatchModel | None:
    """The model as arrays, or None if it has a joint this module does not handle."""
    joints: list[_Joint] = []
    index = {}  # pinocchio joint id -> our index
    masses, levers, inertias = [], [], []
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        kind = jm.shortname()
        parent = int(model.parents[jid])
        M = model.jointPlacements[jid]
        if jid == 1:
            if kind != "JointModelFreeFlyer" or parent != 0:
                return None
            axis, revolute = np.zeros(3), True
        elif kind.startswith(("JointModelR", "JointModelP")) and not kind.startswith(
                ("JointModelRUB", "JointModelPlanar")):
            revolute = kind.startswith("JointModelR")
            suffix = kind.rsplit("JointModel", 1)[1][1:]
            if suffix in _AXES:
                axis = np.array(_AXES[suffix])
            elif suffix in ("evoluteUnaligned", "rismaticUnaligned"):
                axis = np.asarray(jm.extract().axis, dtype=float).copy()
            else:
                return None
        else:
            return None
        index[jid] = len(joints)
        joints.append(_Joint(index.get(parent, -1), M.rotation.copy(), M.translation.copy(),
                             axis, revolute, int(jm.idx_q), int(jm.idx_v)))
        inertia = model.inertias[jid]
        masses.append(float(inertia.mass))
        levers.append(np.asarray(inertia.lever, dtype=float).copy())
        inertias.append(np.asarray(inertia.inertia, dtype=float).copy())
    return BatchModel(tuple(joints), np.array(masses), np.array(levers), np.array(inertias),
                      float(np.sum(masses)))


def _axis_rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations by ``angle`` (n,) about a fixed unit ``axis`` (Rodrigues)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _quat_matrix(quat_xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = quat_xyzw.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


@dataclass
class BatchState:
    """Every joint frame's pose and velocity, world frame, for every step."""

    R: np.ndarray  # (nj, n, 3, 3) joint frame orientation
    p: np.ndarray  # (nj, n, 3) joint frame origin
    w: np.ndarray  # (nj, n, 3) angular velocity
    v: np.ndarray  # (nj, n, 3) linear velocity of the joint frame origin


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of two (n, 3) arrays (faster than ``np.cross`` here)."""
    out = np.empty_like(a)
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    np.subtract(a1 * b2, a2 * b1, out=out[:, 0])
    np.subtract(a2 * b0, a0 * b2, out=out[:, 1])
    np.subtract(a0 * b1, a1 * b0, out=out[:, 2])
    return out


def _aligned(axis: np.ndarray) -> int:
    """0, 1 or 2 for a unit axis along +x, +y or +z; -1 for any other."""
    k = int(np.flatnonzero(axis)[0]) if np.count_nonzero(axis) == 1 else -1
    return k if k >= 0 and axis[k] == 1.0 else -1


def _turn(R: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """``R @ rot(axis, angle)`` for (n, 3, 3) ``R``: for an axis along x, y or z the two
    other columns of ``R`` mix (cos, sin); any other axis by Rodrigues."""
    k = _aligned(axis)
    if k < 0:
        return R @ _axis_rotation(axis, angle)
    i, j = (k + 1) % 3, (k + 2) % 3
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    out = np.empty_like(R)
    out[:, :, k] = R[:, :, k]
    out[:, :, i] = c * R[:, :, i] + s * R[:, :, j]
    out[:, :, j] = c * R[:, :, j] - s * R[:, :, i]
    return out


def forward(bm: BatchModel, Q: np.ndarray, V: np.ndarray) -> BatchState:
    """Poses and velocities of every joint frame, for all rows of ``Q`` (n, nq), ``V``."""
    n, nj = len(Q), len(bm.joints)
    R = np.empty((nj, n, 3, 3))
    p = np.empty((nj, n, 3))
    w = np.empty((nj, n, 3))
    v = np.empty((nj, n, 3))
    quat = Q[:, 3:7]
    R[0] = _quat_matrix(quat / np.linalg.norm(quat, axis=1)[:, None])
    p[0] = Q[:, :3]
    v[0] = np.einsum("kij,kj->ki", R[0], V[:, :3])
    w[0] = np.einsum("kij,kj->ki", R[0], V[:, 3:6])
    eye = np.eye(3)
    for i, joint in enumerate(bm.joints[1:], start=1):
        a = joint.parent
        Ra = R[a]
        np.add(p[a], np.einsum("kab,b->ka", Ra, joint.p), out=p[i])
        R_place = Ra if np.array_equal(joint.R, eye) else Ra @ joint.R
        k = _aligned(joint.axis)
        axis_W = R_place[:, :, k] if k >= 0 else np.einsum("kab,b->ka", R_place, joint.axis)
        rate = V[:, joint.iv][:, None]
        if joint.revolute:
            R[i] = _turn(R_place, joint.axis, Q[:, joint.iq])
            np.add(w[a], axis_W * rate, out=w[i])
            np.add(v[a], _cross(w[a], p[i] - p[a]), out=v[i])
        else:
            R[i] = R_place
            p[i] += axis_W * Q[:, joint.iq][:, None]
            w[i] = w[a]
            v[i] = v[a] + _cross(w[a], p[i] - p[a]) + axis_W * rate
    return BatchState(R, p, w, v)


def com_energy(bm: BatchModel, st: BatchState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CoM (n, 3), CoM velocity (n, 3) and full kinetic energy (n,), world frame."""
    c_W = np.einsum("jkab,jb->jka", st.R, bm.lever)  # each body's CoM offset, world axes
    nj, n = c_W.shape[:2]
    c_W += st.p  # each body's CoM
    v_c = st.v + _cross(st.w.reshape(-1, 3), (c_W - st.p).reshape(-1, 3)).reshape(nj, n, 3)
    m = bm.mass / bm.total_mass
    com = np.einsum("j,jka->ka", m, c_W)
    com_vel = np.einsum("j,jka->ka", m, v_c)
    w_B = np.einsum("jkba,jkb->jka", st.R, st.w)  # angular velocity in each body frame
    rot = np.einsum("jka,jka->k", w_B, np.matmul(w_B, bm.inertia.transpose(0, 2, 1)))
    trans = np.einsum("j,jka,jka->k", bm.mass, v_c, v_c)
    return com, com_vel, 0.5 * (trans + rot)


def frame_motion(st: BatchState, joint: int, R_f: np.ndarray, p_f: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A frame fixed to ``joint``'s body at (``R_f``, ``p_f``): its orientation (n, 3, 3),
    origin (n, 3) and origin's velocity (n, 3), world frame."""
    R = st.R[joint] @ R_f
    offset = st.R[joint] @ p_f
    return R, st.p[joint] + offset, st.v[joint] + _cross(st.w[joint], offset)
