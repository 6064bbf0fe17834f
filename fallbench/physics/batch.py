"""Forward kinematics of a whole recording at once, in one compiled pass.

:meth:`Kinematics.derive` needs, at every step of an episode, the CoM and its velocity,
the full kinetic energy and the IMU link's orientation and velocity, and every link's
pose at the recording's frame rows. Four pinocchio calls per step in a Python loop cost
as much as the simulation; here one numba kernel sweeps the kinematic tree for every
step. The model is pinocchio's (the one model every engine's results are read with), so
the numbers are pinocchio's to rounding (``tests/test_batch_kinematics.py`` compares
them, and the metrics).

Supported joints: the free-flyer root, revolute (about x, y, z or any axis) and
prismatic; for any other joint type (continuous, spherical, ...) :func:`batch_model`
returns None and :meth:`Kinematics.derive` uses pinocchio step by step.

Conventions are pinocchio's: ``q`` holds the root position, its quaternion (x, y, z,
w), then the joint coordinates; ``v`` the root's linear and angular velocity in the
root frame, then the joint rates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class BatchModel:
    """The kinematic tree of a pinocchio model with a free-flyer root, as arrays; joint
    0 is the root, each joint's parent comes before it."""

    parent: np.ndarray  # (nj,) int: parent joint (-1: the root's)
    R: np.ndarray  # (nj, 3, 3) placement in the parent joint's frame
    p: np.ndarray  # (nj, 3)
    axis: np.ndarray  # (nj, 3) unit axis in the joint's own frame
    kind: np.ndarray  # (nj,) int: 0 root, 1 revolute, 2 prismatic
    iq: np.ndarray  # (nj,) int: its coordinate in q
    iv: np.ndarray  # (nj,) int: its rate in v
    mass: np.ndarray  # (nj,) each joint body's mass
    lever: np.ndarray  # (nj, 3) its CoM in the joint frame
    inertia: np.ndarray  # (nj, 3, 3) its rotational inertia about its CoM, joint frame
    total_mass: float
    plain: np.ndarray  # (nj,) bool: the placement does not rotate
    aligned: np.ndarray  # (nj,) int: the axis is +x, +y or +z (0, 1, 2), else -1


def batch_model(model) -> BatchModel | None:
    """The model as arrays, or None if it has a joint this module does not handle."""
    rows = []
    index = {}  # pinocchio joint id -> ours
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        name = jm.shortname()
        parent = int(model.parents[jid])
        if jid == 1:
            if name != "JointModelFreeFlyer" or parent != 0:
                return None
            kind, axis = 0, np.zeros(3)
        else:
            suffix = name.removeprefix("JointModel")
            if suffix[:1] not in ("R", "P") or suffix.startswith(("RUB", "Planar")):
                return None
            kind = 1 if suffix.startswith("R") else 2
            if suffix[1:] in _AXES:
                axis = np.array(_AXES[suffix[1:]])
            elif suffix in ("RevoluteUnaligned", "PrismaticUnaligned"):
                axis = np.asarray(jm.extract().axis, dtype=float).copy()
            else:
                return None
        index[jid] = len(rows)
        M, inertia = model.jointPlacements[jid], model.inertias[jid]
        rows.append((index.get(parent, -1), M.rotation.copy(), M.translation.copy(), axis,
                     kind, int(jm.idx_q), int(jm.idx_v), float(inertia.mass),
                     np.asarray(inertia.lever, float).copy(),
                     np.asarray(inertia.inertia, float).copy()))
    cols = list(zip(*rows, strict=True))
    mass, R, axes = np.array(cols[7]), np.array(cols[1]), np.array(cols[3])
    plain = np.array([np.array_equal(r, np.eye(3)) for r in R])
    aligned = np.array([int(np.flatnonzero(a == 1.0)[0]) if np.count_nonzero(a) == 1
                        and a.max() == 1.0 else -1 for a in axes], np.int64)
    return BatchModel(np.array(cols[0], np.int64), R, np.array(cols[2]), axes,
                      np.array(cols[4], np.int64), np.array(cols[5], np.int64),
                      np.array(cols[6], np.int64), mass, np.array(cols[8]), np.array(cols[9]),
                      float(mass.sum()), plain, aligned)


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _tree(parent, Rp, pp, plain, axis, aligned, kind, col, pos, quat, lin_W, ang_W, qj, vj,
          R, p, w, lin, place, rot, aw):  # pragma: no cover
    """One step: every joint frame's orientation R, origin p, angular velocity w and
    origin velocity lin (world frame), from a recording's row: the root's position,
    quaternion (x, y, z, w) and world-frame velocities, and the joints' angles and rates
    (joint i's in column col[i]); place, rot, aw are scratch."""
    x, y, z, s = quat[0], quat[1], quat[2], quat[3]
    norm = np.sqrt(x * x + y * y + z * z + s * s)
    x, y, z, s = x / norm, y / norm, z / norm, s / norm
    R[0, 0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 0, 1] = 2 * (x * y - z * s)
    R[0, 0, 2] = 2 * (x * z + y * s)
    R[0, 1, 0] = 2 * (x * y + z * s)
    R[0, 1, 1] = 1 - 2 * (x * x + z * z)
    R[0, 1, 2] = 2 * (y * z - x * s)
    R[0, 2, 0] = 2 * (x * z - y * s)
    R[0, 2, 1] = 2 * (y * z + x * s)
    R[0, 2, 2] = 1 - 2 * (x * x + y * y)
    for a in range(3):
        p[0, a] = pos[a]
        lin[0, a] = lin_W[a]
        w[0, a] = ang_W[a]
    for i in range(1, len(parent)):
        j = parent[i]
        for a in range(3):
            p[i, a] = (p[j, a] + R[j, a, 0] * pp[i, 0] + R[j, a, 1] * pp[i, 1]
                       + R[j, a, 2] * pp[i, 2])
        if plain[i]:  # the placement does not turn: the parent's orientation
            for a in range(3):
                for b in range(3):
                    place[a, b] = R[j, a, b]
        else:
            for a in range(3):
                for b in range(3):
                    place[a, b] = (R[j, a, 0] * Rp[i, 0, b] + R[j, a, 1] * Rp[i, 1, b]
                                   + R[j, a, 2] * Rp[i, 2, b])
        ax, ay, az = axis[i, 0], axis[i, 1], axis[i, 2]
        for a in range(3):
            aw[a] = place[a, 0] * ax + place[a, 1] * ay + place[a, 2] * az
        angle, rate = qj[col[i]], vj[col[i]]
        k = aligned[i]
        if kind[i] == 1 and k >= 0:  # about x, y or z: the two other columns turn
            c, sn = np.cos(angle), np.sin(angle)
            u, t = (k + 1) % 3, (k + 2) % 3
            for a in range(3):
                R[i, a, k] = place[a, k]
                R[i, a, u] = c * place[a, u] + sn * place[a, t]
                R[i, a, t] = c * place[a, t] - sn * place[a, u]
                w[i, a] = w[j, a] + aw[a] * rate
        elif kind[i] == 1:  # any other axis: Rodrigues
            c, sn = np.cos(angle), np.sin(angle)
            t = 1.0 - c
            rot[0, 0] = c + ax * ax * t
            rot[0, 1] = ax * ay * t - az * sn
            rot[0, 2] = ax * az * t + ay * sn
            rot[1, 0] = ay * ax * t + az * sn
            rot[1, 1] = c + ay * ay * t
            rot[1, 2] = ay * az * t - ax * sn
            rot[2, 0] = az * ax * t - ay * sn
            rot[2, 1] = az * ay * t + ax * sn
            rot[2, 2] = c + az * az * t
            for a in range(3):
                for b in range(3):
                    R[i, a, b] = (place[a, 0] * rot[0, b] + place[a, 1] * rot[1, b]
                                  + place[a, 2] * rot[2, b])
                w[i, a] = w[j, a] + aw[a] * rate
        else:  # prismatic
            for a in range(3):
                for b in range(3):
                    R[i, a, b] = place[a, b]
                p[i, a] += aw[a] * angle
                w[i, a] = w[j, a]
        dx, dy, dz = p[i, 0] - p[j, 0], p[i, 1] - p[j, 1], p[i, 2] - p[j, 2]
        lin[i, 0] = lin[j, 0] + w[j, 1] * dz - w[j, 2] * dy
        lin[i, 1] = lin[j, 1] + w[j, 2] * dx - w[j, 0] * dz
        lin[i, 2] = lin[j, 2] + w[j, 0] * dy - w[j, 1] * dx
        if kind[i] == 2:
            for a in range(3):
                lin[i, a] += aw[a] * rate


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _scratch(nj):  # pragma: no cover
    return (np.empty((nj, 3, 3)), np.empty((nj, 3)), np.empty((nj, 3)), np.empty((nj, 3)),
            np.empty((3, 3)), np.empty((3, 3)), np.empty(3))


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _series(parent, Rp, pp, plain, axis, aligned, kind, col, mass, lever, inertia,
            total_mass, pos, quat, lin_W, ang_W, qj, vj, fjoint, fR, fp, com, vcom, ke, frot,
            fvel):  # pragma: no cover
    nj = len(parent)
    R, p, w, lin, place, rot, aw = _scratch(nj)
    off = np.empty(3)
    for k in range(len(pos)):
        _tree(parent, Rp, pp, plain, axis, aligned, kind, col, pos[k], quat[k], lin_W[k],
              ang_W[k], qj[k], vj[k], R, p, w, lin, place, rot, aw)
        cx = cy = cz = vx = vy = vz = e = 0.0
        for i in range(nj):
            c0 = R[i, 0, 0] * lever[i, 0] + R[i, 0, 1] * lever[i, 1] + R[i, 0, 2] * lever[i, 2]
            c1 = R[i, 1, 0] * lever[i, 0] + R[i, 1, 1] * lever[i, 1] + R[i, 1, 2] * lever[i, 2]
            c2 = R[i, 2, 0] * lever[i, 0] + R[i, 2, 1] * lever[i, 1] + R[i, 2, 2] * lever[i, 2]
            vc0 = lin[i, 0] + w[i, 1] * c2 - w[i, 2] * c1
            vc1 = lin[i, 1] + w[i, 2] * c0 - w[i, 0] * c2
            vc2 = lin[i, 2] + w[i, 0] * c1 - w[i, 1] * c0
            m = mass[i]
            cx += m * (p[i, 0] + c0)
            cy += m * (p[i, 1] + c1)
            cz += m * (p[i, 2] + c2)
            vx += m * vc0
            vy += m * vc1
            vz += m * vc2
            # the angular velocity in the body frame, and its inertia's quadratic form
            b0 = R[i, 0, 0] * w[i, 0] + R[i, 1, 0] * w[i, 1] + R[i, 2, 0] * w[i, 2]
            b1 = R[i, 0, 1] * w[i, 0] + R[i, 1, 1] * w[i, 1] + R[i, 2, 1] * w[i, 2]
            b2 = R[i, 0, 2] * w[i, 0] + R[i, 1, 2] * w[i, 1] + R[i, 2, 2] * w[i, 2]
            J00, J01, J02 = inertia[i, 0, 0], inertia[i, 0, 1], inertia[i, 0, 2]
            J10, J11, J12 = inertia[i, 1, 0], inertia[i, 1, 1], inertia[i, 1, 2]
            J20, J21, J22 = inertia[i, 2, 0], inertia[i, 2, 1], inertia[i, 2, 2]
            e += m * (vc0 * vc0 + vc1 * vc1 + vc2 * vc2) + (
                b0 * (J00 * b0 + J01 * b1 + J02 * b2)
                + b1 * (J10 * b0 + J11 * b1 + J12 * b2)
                + b2 * (J20 * b0 + J21 * b1 + J22 * b2))
        com[k, 0], com[k, 1], com[k, 2] = cx / total_mass, cy / total_mass, cz / total_mass
        vcom[k, 0], vcom[k, 1], vcom[k, 2] = vx / total_mass, vy / total_mass, vz / total_mass
        ke[k] = 0.5 * e
        f = fjoint
        for a in range(3):
            for b in range(3):
                frot[k, a, b] = (R[f, a, 0] * fR[0, b] + R[f, a, 1] * fR[1, b]
                                 + R[f, a, 2] * fR[2, b])
            off[a] = R[f, a, 0] * fp[0] + R[f, a, 1] * fp[1] + R[f, a, 2] * fp[2]
        fvel[k, 0] = lin[f, 0] + w[f, 1] * off[2] - w[f, 2] * off[1]
        fvel[k, 1] = lin[f, 1] + w[f, 2] * off[0] - w[f, 0] * off[2]
        fvel[k, 2] = lin[f, 2] + w[f, 0] * off[1] - w[f, 1] * off[0]


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _poses(parent, Rp, pp, plain, axis, aligned, kind, col, bpos, quat, qj, fjoints, fR, fp,
           pos, rot_out):  # pragma: no cover
    R, p, w, lin, place, rot, aw = _scratch(len(parent))
    zero3, zeroj = np.zeros(3), np.zeros(qj.shape[1])
    for k in range(len(bpos)):
        _tree(parent, Rp, pp, plain, axis, aligned, kind, col, bpos[k], quat[k], zero3, zero3,
              qj[k], zeroj, R, p, w, lin, place, rot, aw)
        for f in range(len(fjoints)):
            j = fjoints[f]
            for a in range(3):
                if j < 0:  # a frame on the universe
                    pos[k, f, a] = fp[f, a]
                    for b in range(3):
                        rot_out[k, f, a, b] = fR[f, a, b]
                    continue
                pos[k, f, a] = p[j, a] + R[j, a, 0] * fp[f, 0] + R[j, a, 1] * fp[f, 1] \
                    + R[j, a, 2] * fp[f, 2]
                for b in range(3):
                    rot_out[k, f, a, b] = (R[j, a, 0] * fR[f, 0, b] + R[j, a, 1] * fR[f, 1, b]
                                           + R[j, a, 2] * fR[f, 2, b])


def _tree_args(bm: BatchModel, columns: np.ndarray) -> tuple:
    return (bm.parent, bm.R, bm.p, bm.plain, bm.axis, bm.aligned, bm.kind,
            np.asarray(columns, np.int64))


def _c(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float)


def series(bm: BatchModel, rec, columns: np.ndarray, frame_joint: int, frame_R, frame_p
           ) -> tuple:
    """Per row of a recording (:class:`~fallbench.core.recording.EpisodeRecord`; joint i's
    angle and rate in column ``columns[i]`` of its joint arrays): CoM (n, 3), CoM
    velocity, full kinetic energy (n,), and the orientation (n, 3, 3) and origin velocity
    (n, 3) of a frame fixed to joint ``frame_joint``'s body at (``frame_R``,
    ``frame_p``), world frame."""
    n = rec.n
    com, vcom, fvel = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    ke, frot = np.empty(n), np.empty((n, 3, 3))
    _series(*_tree_args(bm, columns), bm.mass, bm.lever, bm.inertia, bm.total_mass,
            _c(rec["base_pos_W"]), _c(rec["base_quat_xyzw"]), _c(rec["base_linvel_W"]),
            _c(rec["base_angvel_W"]), _c(rec["joint_pos_rad"]), _c(rec["joint_vel_radps"]),
            int(frame_joint), _c(frame_R), _c(frame_p), com, vcom, ke, frot, fvel)
    return com, vcom, ke, frot, fvel


def poses(bm: BatchModel, rec, rows: np.ndarray, columns: np.ndarray,
          frame_joints: np.ndarray, frame_R: np.ndarray, frame_p: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """At the recording's ``rows``: positions (n, nf, 3) and orientations (n, nf, 3, 3)
    of frames fixed to joints ``frame_joints`` (nf,; -1: fixed in the world) at
    (``frame_R``, ``frame_p``)."""
    n, nf = len(rows), len(frame_joints)
    pos, rot = np.empty((n, nf, 3)), np.empty((n, nf, 3, 3))
    _poses(*_tree_args(bm, columns), _c(rec["base_pos_W"][rows]),
           _c(rec["base_quat_xyzw"][rows]), _c(rec["joint_pos_rad"][rows]),
           np.asarray(frame_joints, np.int64), _c(frame_R), _c(frame_p), pos, rot)
    return pos, rot


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _quats(R, out):  # pragma: no cover
    for k in range(len(R)):
        M = R[k]
        tr = M[0, 0] + M[1, 1] + M[2, 2]
        choice, best = 3, tr
        for a in range(3):
            if M[a, a] > best:
                choice, best = a, M[a, a]
        if choice == 3:
            x, y, z, w = M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1], 1.0 + tr
        else:
            i = choice
            j, m = (i + 1) % 3, (i + 2) % 3
            q = np.empty(3)
            q[i] = 1.0 - tr + 2.0 * M[i, i]
            q[j] = M[j, i] + M[i, j]
            q[m] = M[m, i] + M[i, m]
            x, y, z, w = q[0], q[1], q[2], M[m, j] - M[j, m]
        norm = np.sqrt(x * x + y * y + z * z + w * w)
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = x / norm, y / norm, z / norm, w / norm


def quaternions_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4), x y z w, of rotation matrices (..., 3, 3): the largest-
    component (Shepperd) method, the same quaternions as scipy's ``from_matrix``."""
    flat = np.ascontiguousarray(R, float).reshape(-1, 3, 3)
    out = np.empty((len(flat), 4))
    _quats(flat, out)
    return out.reshape(*R.shape[:-2], 4)
