"""A conformance suite for simulator backends, public so plugin authors can run it.

``check_simulator(make_sim, robot)`` runs each check below on a fresh simulator made by
``make_sim(robot, timestep_s)`` and returns one :class:`Check` per item; the
``assert_conformant`` wrapper raises with every failure listed. In a test::

    from fallbench.testing import assert_conformant
    assert_conformant(MySimulator, robot)

Checks (limits in the :data:`LIMITS` table):

- ``mass``: the engine's total mass equals the URDF mass;
- ``standing_com``: the engine's standing CoM equals pinocchio's on the same posture;
- ``support_force``: at rest, the summed foot normal force equals m g;
- ``standing_drift``: 5 s with the standing PD and no push moves the CoM less than 1 cm;
- ``finite``: no non-finite values in a recorded episode (1 s with a 0.1 s push that
  changes the robot's velocity by :data:`PUSH_DV_MPS`);
- ``deterministic``: the same inputs twice give identical recordings;
- ``drop_impulse``: dropped 5 cm onto its feet, the contact impulse over the landing
  balances the momentum change (impulse - m g T = m dv) to within 5% of m v_impact;
- ``timestep``: the time step given is the time step used and reported;
- ``torque_command``: ``JointCommand(kp = 0, kd = 0, tau_ff)`` is a pure torque command,
  clipped to the effort: on the robot in free fall (no contact; uniform gravity makes no
  joint acceleration), a torque on one joint changes its speed as pinocchio's
  free-floating dynamics predict, within 5 % (the URDF joint damping integrated
  explicitly, as pybullet does, or backward against the whole mass matrix, as MuJoCo's
  implicitfast and DART do: the closer of the two; they part where the damping is large
  against a light subtree, 5 % on the iCub's torso), with
  ``q_des`` far away (kp = 0 must ignore it); 3x the effort moves it as the effort does,
  and the recorded actuator torque is the clipped one (:func:`check_torque_command`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fallbench.core.controller import Controller
from fallbench.core.robot import Robot
from fallbench.core.simulator import Simulator
from fallbench.physics.kinematics import GRAVITY_MPS2, Kinematics

LIMITS = {
    "mass_rel": 1e-3,  # 0.1 %
    "standing_com_m": 0.002,  # 2 mm
    "support_force_rel": 0.01,  # 1 %
    "standing_drift_m": 0.01,  # 1 cm
    "drop_impulse_rel": 0.05,  # 5 % of m v_impact
    "torque_command_rel": 0.05,  # 5 % of the predicted change of joint speed
}
TORQUE_STEPS = 5  # steps of the torque_command check (5 ms at 1 ms)
TORQUE_FRACTION = 0.2  # of the joint's effort: the torque_command check's unclipped torque
TORQUE_LIFT_M = 1.0  # m, the robot's feet above the floor in the torque_command check
DROP_HEIGHT_M = 0.05  # m, feet above the floor at release
#: The recorded push of the ``finite`` and ``deterministic`` checks: 0.1 s at the trunk,
#: the same change of velocity for every robot (300 N on the 55 kg full-size robot).
PUSH_DV_MPS = 300.0 * 0.1 / 55.0
TIMESTEP_S = 0.001  # s


@dataclass
class Check:
    name: str
    passed: bool
    value: float
    limit: float
    detail: str = ""

    def __str__(self) -> str:
        mark = "ok  " if self.passed else "FAIL"
        return f"{mark} {self.name}: {self.value:.6g} (limit {self.limit:.6g}) {self.detail}"


class _Hold(Controller):
    """Hold the standing posture with the robot's gains (no plugin lookup needed)."""

    def command(self, t_s, sim):
        return None


def _stand(sim: Simulator, robot: Robot, base_height_m: float) -> None:
    sim.reset(base_height_m)
    sim.apply(_Hold(robot).reset(sim))


def _com_W(kin: Kinematics, sim: Simulator) -> tuple[np.ndarray, np.ndarray]:
    import pinocchio as pin

    st = sim.state()
    quat = st.base_quat_xyzw / np.linalg.norm(st.base_quat_xyzw)
    q = kin.q(st.base_pos_W, quat, st.joint_pos_rad)
    v = kin.v(quat, st.base_linvel_W, st.base_angvel_W, st.joint_vel_radps)
    com = pin.centerOfMass(kin.model, kin.data, q, v)
    return com.copy(), kin.data.vcom[0].copy()


def _episode(sim: Simulator, robot: Robot, base_height_m: float,
             n_steps: int) -> dict[str, np.ndarray]:
    """1 s: stand, then a 0.1 s push from behind (:data:`PUSH_DV_MPS`), recorded."""
    push_N = robot.total_mass_kg * PUSH_DV_MPS / (100 * sim.timestep_s)
    _stand(sim, robot, base_height_m)
    sim.start_recording(n_steps)
    trunk = robot.link("trunk")
    for k in range(n_steps):
        if k == 100:
            sim.set_external_force(trunk, np.array([push_N, 0.0, 0.0]))
        elif k == 200:
            sim.set_external_force(trunk, None)
        sim.step()
    return sim.stop_recording()


def check_simulator(make_sim: Callable[[Robot, float], Simulator], robot: Robot,
                    timestep_s: float = TIMESTEP_S) -> list[Check]:
    kin = Kinematics(robot)
    base_h = kin.standing_base_height()
    m = kin.mass_kg
    weight_N = m * GRAVITY_MPS2
    feet = [robot.link_names.index(link) for role in ("left_foot", "right_foot")
            for link in robot.role_links(role)]  # a foot and its subtree (toes, sole)
    checks: list[Check] = []

    sim = make_sim(robot, timestep_s)
    rel = abs(sim.total_mass_kg() - robot.total_mass_kg) / robot.total_mass_kg
    checks.append(Check("mass", rel <= LIMITS["mass_rel"], rel, LIMITS["mass_rel"],
                        f"engine {sim.total_mass_kg():.4f} kg, URDF {robot.total_mass_kg} kg"))

    _stand(sim, robot, base_h)
    err = float(np.linalg.norm(sim.com_pos_W() - kin.com(kin.standing_q())))
    checks.append(Check("standing_com", err <= LIMITS["standing_com_m"], err,
                        LIMITS["standing_com_m"], "engine CoM vs pinocchio, m"))

    com0 = sim.com_pos_W()
    n_stand = int(round(5.0 / timestep_s))
    support = []
    for k in range(n_stand):
        sim.step()
        if k >= n_stand - int(round(0.5 / timestep_s)):
            support.append(sim.contact_normal_forces()[feet].sum())
    rel = abs(np.mean(support) - weight_N) / weight_N
    checks.append(Check("support_force", rel <= LIMITS["support_force_rel"], rel,
                        LIMITS["support_force_rel"], f"{np.mean(support):.2f} N vs m g "
                        f"{weight_N:.2f} N"))
    drift = float(np.linalg.norm((sim.com_pos_W() - com0)[:2]))
    checks.append(Check("standing_drift", drift <= LIMITS["standing_drift_m"], drift,
                        LIMITS["standing_drift_m"], "horizontal CoM drift over 5 s, m"))
    t_expected = n_stand * timestep_s
    dt_used = float(sim.report().get("timestep_s", float("nan")))
    ok = abs(sim.time_s - t_expected) < 1e-6 and dt_used == timestep_s
    checks.append(Check("timestep", ok, dt_used, timestep_s,
                        f"reported {dt_used}, simulated {sim.time_s:.6f} s in {n_stand} steps"))

    n_ep = int(round(1.0 / timestep_s))
    first = _episode(sim, robot, base_h, n_ep)
    finite = all(np.all(np.isfinite(v)) for v in first.values())
    checks.append(Check("finite", finite, float(finite), 1.0,
                        f"recorded 1 s with a {m * PUSH_DV_MPS / 0.1:.0f} N push"))
    second = _episode(make_sim(robot, timestep_s), robot, base_h, n_ep)
    same = first.keys() == second.keys() and all(
        np.array_equal(first[k], second[k], equal_nan=True) for k in first)
    again = _episode(sim, robot, base_h, n_ep)  # the same instance, after a reset
    same_reset = all(np.array_equal(first[k], again[k], equal_nan=True) for k in first)
    checks.append(Check("deterministic", same and same_reset, float(same and same_reset), 1.0,
                        f"fresh instance identical: {same}; after reset identical: "
                        f"{same_reset}"))

    checks.append(_drop_check(sim, robot, kin, base_h, m, timestep_s))
    checks.append(check_torque_command(sim, robot, kin))
    return checks


def check_torque_command(sim: Simulator, robot: Robot, kin: Kinematics | None = None
                         ) -> Check:
    """The ``torque_command`` check (module docstring) on ``sim``: the joint with the
    largest effective inertia, first at :data:`TORQUE_FRACTION` of its effort, then at
    -3x its effort (clipped to -effort). The prediction integrates pinocchio's
    free-floating dynamics (``aba``, the URDF joint damping, semi-implicit Euler) over the
    same steps: the other joints' motion slows the joint by about 10 % in 5 ms."""
    import pinocchio as pin

    from fallbench.core.simulator import JointCommand

    kin = kin or Kinematics(robot)
    model, data = kin.model, kin.data
    q0 = kin.standing_q()
    q0[2] += TORQUE_LIFT_M
    minv = pin.computeMinverse(model, data, q0)
    j = int(np.argmin(np.diag(minv)[kin._v_idx]))  # the largest I_eff = 1 / (M^-1)_jj
    vj = int(kin._v_idx[j])
    joint = robot.joint_names[j]
    effort = float(robot.urdf.joint(joint).effort_Nm)
    damping = np.zeros(model.nv)
    damping[kin._v_idx] = [robot.urdf.joint(x).damping_Nms_per_rad for x in robot.joint_names]
    model_gravity = model.gravity.linear.copy()
    model.gravity.linear = np.array([0.0, 0.0, -sim.gravity_mps2])
    nj, dt = len(robot.joint_names), sim.timestep_s
    worst, details = 0.0, []

    def predicted(tau_v: np.ndarray, implicit: bool) -> float:
        """The joint's speed after the steps: the URDF damping integrated explicitly
        (pybullet) or backward (MuJoCo's implicitfast, DART), ``(M + h D) dv = h (tau - C
        - D v)``."""
        q, v = q0.copy(), np.zeros(model.nv)
        for _ in range(TORQUE_STEPS):
            if implicit:
                M = pin.crba(model, data, q)
                M = np.triu(M) + np.triu(M, 1).T
                bias = pin.rnea(model, data, q, v, np.zeros(model.nv))
                v = v + dt * np.linalg.solve(M + dt * np.diag(damping),
                                             tau_v - bias - damping * v)
            else:
                v = v + dt * pin.aba(model, data, q, v, tau_v - damping * v)
            q = pin.integrate(model, q, v * dt)
        return float(v[vj])

    try:
        for tau_asked, tau_applied in ((TORQUE_FRACTION * effort, TORQUE_FRACTION * effort),
                                       (-3.0 * effort, -effort)):
            tau_v = np.zeros(model.nv)
            tau_v[vj] = tau_applied
            expected = predicted(tau_v, implicit=False)
            expected_implicit = (predicted(tau_v, implicit=True) if damping.any()
                                 else expected)
            sim.reset(kin.standing_base_height() + TORQUE_LIFT_M)
            qd0 = sim.state().joint_vel_radps[j]
            tau = np.zeros(nj)
            tau[j] = tau_asked
            far = sim.state().joint_pos_rad + 1.0  # kp = 0: q_des must not matter
            sim.apply(JointCommand(far, np.zeros(nj), np.zeros(nj), tau))
            for _ in range(TORQUE_STEPS):
                sim.step()
            dqd = float(sim.state().joint_vel_radps[j] - qd0)
            rel = min(abs(dqd - expected) / abs(expected),
                      abs(dqd - expected_implicit) / abs(expected_implicit))
            recorded = float(sim.joint_torques()[j])
            if np.isfinite(recorded):  # a backend that records torques records the clipped one
                rel = max(rel, abs(recorded - tau_applied) / abs(tau_applied))
            worst = max(worst, rel)
            against = (f"{expected:+.4f}" if expected_implicit == expected else
                       f"{expected:+.4f} (damping implicit: {expected_implicit:+.4f})")
            details.append(f"{tau_asked:+.1f} N m: dqd {dqd:+.4f} rad/s vs {against}, "
                           f"recorded {recorded:+.2f} N m")
    finally:
        model.gravity.linear = model_gravity
    return Check("torque_command", worst <= LIMITS["torque_command_rel"], worst,
                 LIMITS["torque_command_rel"], f"{joint} in free fall, {TORQUE_STEPS} steps; "
                 + "; ".join(details))


def _drop_check(sim, robot, kin, base_h, m, dt) -> Check:
    """Momentum balance of a 5 cm drop onto the feet: sum F dt - m g T = m (v_T - v_0)."""
    _stand(sim, robot, base_h + DROP_HEIGHT_M)
    _, v_prev = _com_W(kin, sim)
    v_impact = None
    impulse, steps_after, window = 0.0, 0, int(round(0.3 / dt))
    for _ in range(int(round(1.0 / dt))):
        sim.step()
        f = float(sim.contact_normal_forces().sum())
        if v_impact is None and f > 1.0:
            v_impact = v_prev[2]
        _, v_now = _com_W(kin, sim)
        if v_impact is not None:
            impulse += f * dt
            steps_after += 1
            if steps_after == window:
                break
        v_prev = v_now
    if v_impact is None:
        return Check("drop_impulse", False, float("nan"), LIMITS["drop_impulse_rel"],
                     "the robot never touched the floor")
    T = steps_after * dt
    expected = m * (v_now[2] - v_impact) + m * GRAVITY_MPS2 * T
    rel = abs(impulse - expected) / (m * abs(v_impact))
    return Check("drop_impulse", rel <= LIMITS["drop_impulse_rel"], rel,
                 LIMITS["drop_impulse_rel"],
                 f"impulse {impulse:.2f} N s vs m dv + m g T = {expected:.2f} N s "
                 f"(m v_impact = {m * abs(v_impact):.2f} N s)")


def assert_conformant(make_sim: Callable[[Robot, float], Simulator], robot: Robot) -> None:
    checks = check_simulator(make_sim, robot)
    failed = [c for c in checks if not c.passed]
    if failed:
        raise AssertionError("simulator is not conformant:\n" + "\n".join(map(str, checks)))


# Executor checks -------------------------------------------------------------------
def die_once(args) -> int:
    """A task for executor tests: ``(marker_path, value, always)``. The first run (or
    every run, if ``always``) kills its own worker process; a retry returns ``value``."""
    import os
    from pathlib import Path

    marker, value, always = args
    marker = Path(marker)
    if always or not marker.exists():
        marker.write_text("died")
        os._exit(13)  # no cleanup, no exception: the worker is simply gone
    return value


# The robot checker ---------------------------------------------------------------------
@dataclass
class EngineCheck:
    """One engine's conformance of a robot, and its speed."""

    engine: str
    checks: list[Check]
    steps_per_s: float
    substeps: int | None  # PyBullet's engine steps per fallbench step

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def value(self, name: str) -> float:
        return next(c.value for c in self.checks if c.name == name)


def standing_height_m(kin: Kinematics) -> float:
    """The standing robot's height: its highest collision point, feet on the floor."""
    import pinocchio as pin

    from fallbench.physics.geometry import shape_lowest_point

    q = kin.standing_q()
    pin.framesForwardKinematics(kin.model, kin.data, q)
    flip = pin.SE3(np.diag([1.0, 1.0, -1.0]) @ np.eye(3), np.zeros(3))  # lowest of -z: highest
    top = -np.inf
    for i, link in enumerate(kin.robot.urdf.links):
        T = kin.data.oMf[kin.frame_ids[i]]
        for shape in link.collisions:
            if shape.kind in ("box", "cylinder", "sphere", "mesh"):
                mirrored = flip * T
                top = max(top, -float(shape_lowest_point(shape, mirrored)[2]))
    return top


def check_engine(make_sim: Callable[[Robot, float], Simulator], robot: Robot,
                 engine: str, timestep_s: float = TIMESTEP_S) -> EngineCheck:
    """The conformance suite on one engine, and its steps per second standing."""
    import time

    checks = check_simulator(make_sim, robot, timestep_s)
    sim = make_sim(robot, timestep_s)
    kin = Kinematics(robot)
    _stand(sim, robot, kin.standing_base_height())
    n = int(round(1.0 / timestep_s))
    t0 = time.perf_counter()
    for _ in range(n):
        sim.step()
    rate = n / (time.perf_counter() - t0)
    substeps = sim.report().get("substeps")
    sim.close()
    return EngineCheck(engine, checks, rate, substeps)
