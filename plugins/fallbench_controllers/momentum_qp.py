"""Whole-body inverse dynamics as one QP (the momentum controller's solver).

Variables ``x = [qdd, f]``: pinocchio's generalised accelerations (``nv``: the free
flyer's 6 in the base frame, then the joints) and one world-frame force (N) at each of
the four corners of each sole in contact. Four corner forces in friction pyramids give
a foot wrench whose centre of pressure lies inside the sole rectangle by construction.

Constraints (hard):

- the floating-base rows of ``M qdd + h = S^T tau + sum_c J_c^T G_c f_c`` (6);
- friction pyramids ``|f_x|, |f_y| <= mu f_z`` and ``f_z_min <= f_z <= f_z_max`` per corner
  (``f_z_max`` unloads a foot before it lifts);
- joint torques within the URDF effort limits (times ``torque_margin``):
  ``tau = M_a qdd + h_a + D v_a - (J^T G f)_a``, with ``D`` the URDF joint damping the
  engines apply.

Objective: weighted least squares of tasks ``A x = b``: first, with a weight of
``contact_weight`` (1e4: 1 m/s^2 of a foot costs as 100 N of momentum rate), each foot
in contact does not accelerate,
``J_c qdd + Jdot_c v = -K_c v_c`` (6 a foot; ``J_c`` the foot frame's LOCAL_WORLD_ALIGNED
Jacobian, ``K_c`` a small velocity damping): a task, not a constraint, so that the QP
has a solution even where the torque limits cannot hold the feet; then those the
controller gives:
the centroidal momentum rate ``A_G qdd + Adot_G v = hdot_des`` (``pin.computeCentroidal
MapTimeVariation``; linear and angular rows weighted separately), joint posture,
frame accelerations (swing foot, trunk orientation), and a small regularisation of
``qdd`` and ``f``. Solver: proxsuite's dense ProxQP, warm-started, one instance per set
of feet in contact, kept for the process and emptied at each episode's start
(:meth:`WholeBodyQP.reset`). quadprog's active set was tried and not kept: 0.54 ms
against 0.71 ms on 50 captured QPs with random velocities, but 0.84-1.0 ms against
0.67-0.71 ms a solve in the control loop (the machine loaded by other jobs). An
unsolved QP reports its status (``infeasible``, ``max_iter``, ...).

Units: SI (m, rad, N, N m, s); world frame z up; pinocchio's ``q``/``v`` layout.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SOLE_TOL_M = 0.005  # collision points this close to the lowest one are on the sole


#: proxsuite's build without vectorisation (its Python extension module)
GENERIC_BUILD = "proxsuite.proxsuite_pywrap"


def proxsuite_module():
    """proxsuite, loaded as its generic (not vectorised) build where it is not loaded yet.

    proxsuite 0.8 chooses its build when it is imported, from the CPU's instruction
    sets. Its AVX2 and AVX-512 builds round in the last bits depending on where a
    solver's buffers lie in memory (docs/momentum.md, determinism), so two processes
    could disagree on a marginal push; the generic build gives the same bits in every
    process, and is as fast on this QP (0.141 against 0.150 ms a solve of 2000 QPs
    captured from a balancing episode, CPU time, the same run). Here the instruction
    set checks answer no while proxsuite is imported. If other code imported proxsuite
    first, its build stays (:func:`proxsuite_build` tells which)."""
    import sys
    import types

    if "proxsuite" not in sys.modules:
        checks = types.ModuleType("proxsuite.instructionset")
        checks.has_AVX512F = checks.has_AVX2 = lambda: False
        real = sys.modules.get("proxsuite.instructionset")
        sys.modules["proxsuite.instructionset"] = checks
        try:
            import proxsuite
        finally:
            if real is None:
                sys.modules.pop("proxsuite.instructionset", None)
            else:
                sys.modules["proxsuite.instructionset"] = real
    import proxsuite

    return proxsuite


def proxsuite_build() -> str:
    """The name of the proxsuite build this process uses (after :func:`proxsuite_module`)."""
    module = getattr(proxsuite_module(), "_submodule", None)
    return getattr(module, "__name__", "unknown")


def sole_corners(kin, foot_links: tuple[str, ...]) -> np.ndarray:
    """The sole rectangle of a foot, four corners (4, 3) in the first link's frame.

    The collision points (box corners, mesh vertices, cylinder rims, sphere bottoms) of
    the foot's links within :data:`SOLE_TOL_M` of the lowest one, standing; their
    bounding rectangle in the foot frame, at the lowest point's height."""
    from fallbench.core.urdf import parse_urdf
    from fallbench.physics.geometry import mesh_vertices

    robot = kin.robot
    urdf = parse_urdf(robot.urdf_path)
    q = kin.standing_q()
    pin.framesForwardKinematics(kin.model, kin.data, q)
    main = kin.frame_ids[robot.link_names.index(foot_links[0])]
    T_main_inv = kin.data.oMf[main].inverse()
    points = []
    for link in foot_links:
        i = robot.link_names.index(link)
        T_link = kin.data.oMf[kin.frame_ids[i]]
        for shape in urdf.links[i].collisions:
            R = pin.rpy.rpyToMatrix(*shape.rpy)
            c = np.array(shape.xyz)
            if shape.kind == "box":
                local = np.array(list(itertools.product((-1, 1), repeat=3))) * np.array(
                    shape.size) / 2
            elif shape.kind == "mesh":
                local = mesh_vertices(shape.filename) * np.array(shape.scale)
            elif shape.kind == "cylinder":
                r, h = shape.size
                a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
                ring = np.c_[r * np.cos(a), r * np.sin(a), np.zeros(16)]
                local = np.r_[ring + [0, 0, h / 2], ring - [0, 0, h / 2]]
            elif shape.kind == "sphere":
                local = np.array([[0.0, 0.0, -shape.size[0]]])
            else:
                continue
            pts_link = local @ R.T + c
            points.append(np.array([T_link.act(p) for p in pts_link]))
    if not points:
        raise ValueError(f"robot {robot.name}: foot {foot_links[0]} has no collision shape "
                         "to stand on (robot.yaml roles)")
    world = np.vstack(points)
    sole = world[world[:, 2] <= world[:, 2].min() + SOLE_TOL_M]
    in_foot = np.array([T_main_inv.act(p) for p in sole])
    lo, hi = in_foot.min(axis=0), in_foot.max(axis=0)
    z = float(T_main_inv.act(world[np.argmin(world[:, 2])])[2])
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])


@dataclass
class Task:
    """One least-squares task ``weight * || A qdd - b ||^2`` on the accelerations
    (``A`` (k, nv); ``weight`` a number or one per row)."""

    name: str
    A: np.ndarray
    b: np.ndarray
    weight: np.ndarray | float


@dataclass
class Solution:
    tau: np.ndarray  # (nv - 6,) joint torques, pinocchio's joint order (N m)
    qdd: np.ndarray  # (nv,)
    forces: dict[str, np.ndarray]  # foot -> (4, 3) corner forces, world frame (N)
    status: str
    iterations: int
    hdot: np.ndarray  # (6,) achieved centroidal momentum rate [linear; angular]
    info: dict = field(default_factory=dict)


class WholeBodyQP:
    """The QP of the module docstring for one robot (``kin``: its pinocchio model)."""

    def __init__(self, kin, feet: dict[str, tuple[str, ...]], friction: float = 1.0,
                 friction_margin: float = 0.7, torque_margin: float = 0.98,
                 fz_min_N: float = 1.0, contact_damping_per_s: float = 20.0,
                 reg_qdd: float = 1e-4, reg_force: float = 1e-6,
                 gravity_mps2: float = 9.81, contact_weight: float = 1e4):
        self.kin = kin
        self.model = pin.Model(kin.model)  # a copy: its own gravity
        self.model.gravity.linear = np.array([0.0, 0.0, -gravity_mps2])
        self.data = self.model.createData()
        self.nv = self.model.nv
        robot = kin.robot
        #: foot name -> (its frame id, its sole corners in that frame (4, 3))
        self.feet = {}
        for name, links in feet.items():
            fid = kin.frame_ids[robot.link_names.index(links[0])]
            self.feet[name] = (fid, sole_corners(kin, links))
        names = [self.model.names[j] for j in range(2, self.model.njoints)]
        self.joint_names = names  # pinocchio's order of the actuated joints
        self.effort = np.array([robot.urdf.joint(j).effort_Nm for j in names])
        self.damping = np.array([robot.urdf.joint(j).damping_Nms_per_rad for j in names])
        self.mu = friction * friction_margin
        self.torque_margin = torque_margin
        self.fz_min = fz_min_N
        self.kc = contact_damping_per_s
        self.contact_weight = contact_weight
        self.reg_qdd, self.reg_force = reg_qdd, reg_force
        self._qps: dict[tuple[str, ...], object] = {}
        self._initialised: set[tuple[str, ...]] = set()
        self._rows: dict = {}
        self._bufs: dict = {}
        self._diag = np.arange(self.nv + 12 * len(self.feet))
        self._lower = np.tril_indices(self.nv, -1)
        self._zero_v = np.zeros(self.nv)
        self.mass = float(sum(inertia.mass for inertia in self.model.inertias))
        self._cone = self._friction_rows()

    def reset(self) -> None:
        """Start an episode cold: the solvers emptied (no warm start), new constraint rows
        and a new pinocchio data, so that its result does not depend on the episodes the
        process ran before.

        The solvers are kept, not rebuilt: proxsuite's AVX2/AVX-512 builds (0.8.0) give
        results that depend, in the last bits, on where their internal buffers lie in
        memory (its LDLT storage asks for 16-byte alignment only), so a
        new solver at another address made the first episode of a process differ from
        the later ones (docs/momentum.md, determinism). ``cleanup`` (then ``init`` at the
        next solve) gives the state of a new solver, bit for bit."""
        for qp in self._qps.values():
            qp.cleanup()  # zero warm start and proximal parameters
        self._initialised.clear()
        self._rows.clear()
        self.data = self.model.createData()  # pinocchio keeps quantities between calls

    # Per-step model quantities ---------------------------------------------------------
    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Compute everything the tasks and the QP need at (q, v)."""
        model, data = self.model, self.data
        M = pin.crba(model, data, q)  # (its upper triangle; the lower one is mirrored)
        M[self._lower] = M.T[self._lower]
        self.M = M
        self.h = pin.nonLinearEffects(model, data, q, v).copy()
        pin.computeCentroidalMapTimeVariation(model, data, q, v)  # Ag, dAg, hg, com, oMi
        self.Ag = data.Ag.copy()
        self.dAg_v = data.dAg @ v
        # h_G = A_G v ([linear; angular], N s and N m s): data.hg here is taken about a
        # stale CoM unless the CoM was computed first (computeAllTerms did)
        self.hg = self.Ag @ v
        self.com = data.com[0].copy()
        pin.forwardKinematics(model, data, q, v, self._zero_v)  # frame drifts (a = 0)
        pin.computeJointJacobians(model, data)  # at data.oMi
        pin.updateFramePlacements(model, data)
        self.q, self.v = q, v

    def frame(self, fid: int) -> tuple[pin.SE3, np.ndarray, np.ndarray, np.ndarray]:
        """A frame's placement, LOCAL_WORLD_ALIGNED Jacobian (6, nv), velocity (6,) and
        drift ``Jdot v`` (6,), linear rows first (after :meth:`update`)."""
        model, data = self.model, self.data
        J = pin.getFrameJacobian(model, data, fid, LWA)
        vel = pin.getFrameVelocity(model, data, fid, LWA).vector
        drift = pin.getFrameClassicalAcceleration(model, data, fid, LWA).vector
        return data.oMf[fid], J, vel, drift

    def corners_W(self, foot: str) -> np.ndarray:
        fid, corners = self.feet[foot]
        T = self.data.oMf[fid]
        return corners @ T.rotation.T + T.translation

    def soles_mid_W(self) -> np.ndarray:
        """The midpoint between the two soles' centres (world, m)."""
        return 0.5 * (self.corners_W("left").mean(axis=0) + self.corners_W("right").mean(axis=0))

    # The QP ----------------------------------------------------------------------------
    def _friction_rows(self) -> np.ndarray:
        """Per corner: fx - mu fz <= 0, -fx - mu fz <= 0, the same for y (4, 3)."""
        mu = self.mu
        return np.array([[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu]], float)

    def _constant_rows(self, contacts: tuple[str, ...]):
        """The inequality matrix and bounds of a contact set, friction rows filled (the
        torque rows and the normal-force bounds are written every step)."""
        if contacts not in self._rows:
            nv, na, nc = self.nv, self.nv - 6, len(contacts)
            C = np.zeros((na + 20 * nc, nv + 12 * nc))
            lo, hi = np.full(C.shape[0], -1e20), np.zeros(C.shape[0])
            row = na
            for i in range(nc):
                for k in range(4):
                    col = nv + 12 * i + 3 * k
                    C[row:row + 4, col:col + 3] = self._cone
                    row += 4
            for i in range(nc):
                for k in range(4):
                    C[row, nv + 12 * i + 3 * k + 2] = 1.0
                    row += 1
            self._rows[contacts] = (C, lo, hi)
        return self._rows[contacts]

    def _qp(self, contacts: tuple[str, ...], n: int, n_eq: int, n_in: int):
        proxsuite = proxsuite_module()
        qp = self._qps.get(contacts)
        if qp is None:
            qp = proxsuite.proxqp.dense.QP(n, n_eq, n_in)
            qp.settings.eps_abs = 1e-6
            qp.settings.max_iter = 100
            qp.settings.initial_guess = \
                proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            qp.settings.verbose = False
            self._qps[contacts] = qp
        return qp

    def _buffers(self, contacts: tuple[str, ...]) -> dict:
        """The per-step arrays of a contact set, allocated once and filled in place."""
        if contacts not in self._bufs:
            nv, nc = self.nv, len(contacts)
            n = nv + 12 * nc
            G = np.zeros((6, 12))
            G[:3] = np.tile(np.eye(3), 4)  # the corner forces' sum; moments set per step
            self._bufs[contacts] = {
                "JtG": np.empty((nv, 12 * nc)), "A_c": np.empty((6 * nc, nv)),
                "b_c": np.empty(6 * nc), "A_eq": np.empty((6, n)), "H": np.zeros((n, n)),
                "g": np.zeros(n), "G": G}
        return self._bufs[contacts]

    def solve(self, contacts: tuple[str, ...], tasks: list[Task],
              fz_max_N: dict[str, float] | None = None) -> Solution:
        """Solve with the feet ``contacts`` held and the ``tasks`` (after :meth:`update`)."""
        nv, na = self.nv, self.nv - 6
        nc = len(contacts)
        C, lo, hi = self._constant_rows(contacts)
        buf = self._buffers(contacts)
        # Contact maps: generalised force of the corner forces, J_c^T G_c (nv, 12) a foot.
        JtG, A_c, b_c, G = buf["JtG"], buf["A_c"], buf["b_c"], buf["G"]
        for i, foot in enumerate(contacts):
            fid, corners = self.feet[foot]
            T, J, vel, drift = self.frame(fid)
            r = corners @ T.rotation.T  # corner offsets from the frame origin, world
            # the moment r x f of each corner force: rows of skew(r_k)
            G[3, 1::3], G[3, 2::3] = -r[:, 2], r[:, 1]
            G[4, 0::3], G[4, 2::3] = r[:, 2], -r[:, 0]
            G[5, 0::3], G[5, 1::3] = -r[:, 1], r[:, 0]
            JtG[:, 12 * i:12 * i + 12] = J.T @ G
            A_c[6 * i:6 * i + 6] = J
            b_c[6 * i:6 * i + 6] = -self.kc * vel - drift
        # Equality: the floating base dynamics. The contacts are a task of weight
        # contact_weight (hard, the QP turns infeasible once the torque limits cannot
        # hold the feet; soft, it always has a solution).
        A_eq = buf["A_eq"]
        A_eq[:, :nv] = self.M[:6]
        A_eq[:, nv:] = -JtG[:6]
        b_eq = -self.h[:6]
        tasks = [*tasks, Task("contacts", A_c, b_c, self.contact_weight)]
        # Inequalities: torques (the rest of C is constant for the contact set).
        bias = self.h[6:] + self.damping * self.v[6:]
        C[:na, :nv] = self.M[6:]
        C[:na, nv:] = -JtG[6:]
        limit = self.effort * self.torque_margin
        lo[:na], hi[:na] = -limit - bias, limit - bias
        row = na + 16 * nc
        for foot in contacts:
            top = (fz_max_N or {}).get(foot, 1e20)
            lo[row:row + 4], hi[row:row + 4] = min(self.fz_min, top), top
            row += 4
        # Objective: every task is on qdd; stacked, one product.
        A = np.vstack([task.A for task in tasks])
        b = np.concatenate([task.b for task in tasks])
        w = np.concatenate([task.weight if np.ndim(task.weight) else
                            np.full(len(task.b), task.weight) for task in tasks])
        AtW = A.T * w
        H, g = buf["H"], buf["g"]
        np.matmul(AtW, A, out=H[:nv, :nv])
        np.matmul(AtW, b, out=g[:nv])
        np.negative(g[:nv], out=g[:nv])
        diag = self._diag
        n = len(g)
        H[diag[:nv], diag[:nv]] += self.reg_qdd
        H[diag[nv:n], diag[nv:n]] = self.reg_force  # (the force block is otherwise zero)
        x, status, iterations = self._proxsuite(contacts, H, g, A_eq, b_eq, C, lo, hi)
        qdd, f = x[:nv], x[nv:]
        tau = self.M[6:] @ qdd + bias - JtG[6:] @ f
        forces = {foot: f[12 * i:12 * i + 12].reshape(4, 3) for i, foot in enumerate(contacts)}
        return Solution(tau, qdd, forces, status, iterations, self.Ag @ qdd + self.dAg_v)

    def _proxsuite(self, contacts, H, g, A_eq, b_eq, C, lo, hi):
        """proxsuite's dense ProxQP, warm-started from the last solution of the same
        contact set."""
        qp = self._qp(contacts, len(g), A_eq.shape[0], C.shape[0])
        if contacts in self._initialised:
            qp.update(H, g, A_eq, b_eq, C, lo, hi)
        else:
            qp.init(H, g, A_eq, b_eq, C, lo, hi)
            self._initialised.add(contacts)
        qp.solve()
        status = str(qp.results.info.status).split(".")[-1]
        status = {"PROXQP_SOLVED": "solved", "PROXQP_MAX_ITER_REACHED": "max_iter",
                  "PROXQP_PRIMAL_INFEASIBLE": "infeasible"}.get(status, status.lower())
        return qp.results.x.copy(), status, int(qp.results.info.iter)
