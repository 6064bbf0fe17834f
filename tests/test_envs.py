"""fallbench.envs: Gymnasium's own checker on every engine, the vector environments, the
reward against `fallbench learn`'s cost of the same episode in the runner, what the
robot senses, when an episode ends, and bad input as one line."""

from __future__ import annotations

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from fallbench.config.learning import CostSpec  # noqa: E402
from fallbench.config.scenario import ControllerSpec, EpisodeSpec, Scenario  # noqa: E402
from fallbench.core.plugins import PluginManager  # noqa: E402
from fallbench.envs import ENV_ID  # noqa: E402
from fallbench.envs.fall_env import FallEnv  # noqa: E402
from fallbench.errors import InputError  # noqa: E402
from fallbench.learn.cost import trial_cost  # noqa: E402
from fallbench.run.runner import EpisodeRunner  # noqa: E402

ENGINES = [e for e in ("mujoco", "pybullet", "dart")
           if PluginManager().registry("simulator").get(e).available]


def scenario(**changes) -> dict:
    data = {"name": "env_test", "robot": "fullsize", "simulators": ["mujoco"],
            "controllers": ["none"], "timestep_s": 0.001, "settle_s": 0.2, "duration_s": 0.4,
            "mcap": False,
            "push": {"duration_s": 0.1, "magnitudes_N": [260, 300], "angles_deg": [0, 20]}}
    data.update(changes)
    return data


def run_to_end(env, action=None, **reset):
    obs, info = env.reset(**reset)
    action = np.zeros(env.action_space.shape, np.float32) if action is None else action
    n, done = 0, False
    while not done:
        obs, reward, done, truncated, info = env.step(action)
        assert not truncated
        n += 1
    return obs, reward, info, n


@pytest.mark.parametrize("engine", ENGINES)
def test_check_env_on_every_engine(engine, recwarn):
    env = FallEnv(scenario(settle_s=0.1, duration_s=0.3), engine)
    check_env(env, skip_render_check=True)
    assert not [w for w in recwarn if "gymnasium" in str(w.filename) or "WARN" in
                str(w.message)], [str(w.message) for w in recwarn]
    # 52 values: 20 joint positions and velocities, IMU (4 + 3 + 3), two foot contacts
    assert env.observation_space.shape == (52,) and env.action_space.shape == (20,)
    env.close()


def test_made_by_id_and_vectorised():
    env = gym.make(f"fallbench.envs:{ENV_ID}", scenario=scenario())
    assert env.spec.id == ENV_ID
    env.close()
    sync = gym.vector.SyncVectorEnv([lambda: FallEnv(scenario()) for _ in range(2)])
    obs, info = sync.reset(seed=3)
    assert obs.shape == (2, 52) and len(set(map(tuple, np.c_[info["push_N"],
                                                         info["angle_deg"]]))) >= 1
    for _ in range(3):
        obs, reward, terminated, truncated, info = sync.step(sync.action_space.sample())
    assert np.all(np.isfinite(obs))
    sync.close()
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="async",
                       scenario=scenario(duration_s=0.2))
    obs, _ = vec.reset(seed=0)
    ended = 0
    for _ in range(12):  # 0.1 s after the trigger at 50 Hz: 5 steps, then autoreset
        obs, reward, terminated, truncated, info = vec.step(np.zeros((2, 20), np.float32))
        ended += int(terminated.sum())
        assert np.all(reward[~terminated] == 0.0) and np.all(reward[terminated] < 0)
    assert ended >= 2  # both ended their fall and reported a cost
    vec.close()


def test_reward_is_learns_cost_of_the_same_episode_in_the_runner():
    """Zero offsets hold the standing posture with the robot's PD: the `none`
    controller's episode, stepped by the runner in bulk. The metrics must agree and the
    reward must be -trial_cost, fallbench learn's cost of that episode."""
    sc = scenario(duration_s=1.2)
    learn = {"ke_weight_N_per_J": 30.0}
    env = FallEnv(sc, rest=False, cost={"cost": learn, "metric_weights": {}, "cost_unit_N": 1.0})
    _, reward, info, n = run_to_end(env, options={"push_N": 300, "angle_deg": 20})
    assert n == math.ceil((1.2 - 0.1) * 50)  # from the trigger to the end, at 50 Hz
    runner = EpisodeRunner(Scenario.model_validate(sc))
    result = runner.run(EpisodeSpec("mujoco", ControllerSpec(name="none"), 300.0, 20.0, 0.001),
                        link_poses=False)
    assert result.status == "ok" and info["status"] == "ok"
    for column in ("peak_force_N", "peak_force_10ms_N", "impulse_Ns", "final_com_height_m",
                   "max_kinetic_energy_J", "peak_joint_torque_fraction"):
        assert info["metrics"][column] == pytest.approx(result.row[column], rel=1e-9), column
    cost, _ = trial_cost(result.row, result.per_link, runner.robot,
                         CostSpec(ke_weight_N_per_J=30.0), runner.standing_com_m)
    assert cost > 1000.0  # it fell: impacts and the low-CoM penalty
    assert reward == pytest.approx(-cost, rel=1e-9)
    # The default cost: the same, in robot weights, plus the joint-torque term
    env = FallEnv(sc, rest=False, cost={"cost": learn})
    _, reward2, info2, _ = run_to_end(env, options={"push_N": 300, "angle_deg": 20})
    weight_N = runner.robot.total_mass_kg * 9.81
    parts = info2["cost_parts"]
    assert set(env.metric_weights) >= {"peak_joint_torque_fraction"}
    assert parts["peak_joint_torque_fraction"] == info2["metrics"]["peak_joint_torque_fraction"]
    assert 0 < parts["peak_joint_torque_fraction"] <= 1.0
    extra = sum(parts[c] for c in env.metric_weights)
    assert reward2 == pytest.approx(-(cost / weight_N + extra), rel=1e-9)


def test_what_the_robot_senses_standing_and_after_the_fall():
    """A 1 N push leaves the robot standing: level IMU, gravity on the accelerometer, no
    rotation, both feet down, joints at the standing posture. A 300 N push fells it."""
    env = FallEnv(scenario(settle_s=0.5))
    obs, info = env.reset(options={"push_N": 1.0, "angle_deg": 0.0})
    names = env.layout.observation
    o = dict(zip(names, obs.astype(float)))
    assert info["triggered"]
    quat = np.array([o[f"imu_quat_xyzw/{c}"] for c in "xyzw"])
    assert abs(quat[3]) > 0.99  # the trunk is level
    acc = np.array([o[f"imu_accel_mps2_B/{c}"] for c in "xyz"])
    assert acc[2] == pytest.approx(9.81, abs=0.3) and np.hypot(acc[0], acc[1]) < 0.3
    assert max(abs(o[f"imu_angvel_radps_B/{c}"]) for c in "xyz") < 0.05
    assert o["foot_contact/left"] == o["foot_contact/right"] == 1.0
    posture = env.runner.robot.standing_posture()
    for joint in env.runner.robot.joint_names:
        assert o[f"joint_pos_rad/{joint}"] == pytest.approx(posture.get(joint, 0.0), abs=0.03)
    # the fall: the episode ends at rest, well before 3 s, lying down
    env = FallEnv(scenario(duration_s=3.0))
    obs, _, info, _ = run_to_end(env, options={"push_N": 300.0, "angle_deg": 0.0})
    o = dict(zip(names, obs.astype(float)))
    assert info["duration_s"] < 2.9
    assert info["metrics"]["final_com_height_m"] < 0.35
    assert abs(o["imu_quat_xyzw/w"]) < 0.9  # the trunk is no longer upright
    assert np.linalg.norm(env.episode.sim.state().base_linvel_W) < 0.05


def test_pushes_are_sampled_from_the_scenario():
    env = FallEnv(scenario())
    listed = {env.reset(seed=s)[1]["push_N"] for s in range(8)}
    assert listed <= {260.0, 300.0} and len(listed) == 2
    env = FallEnv(scenario(), push_sampling="range")
    pushes = [env.reset(seed=s)[1] for s in range(4)]
    assert all(260 <= p["push_N"] <= 300 and 0 <= p["angle_deg"] <= 20 for p in pushes)
    assert len({p["push_N"] for p in pushes}) == 4
    a, _ = env.reset(seed=5)
    b, _ = env.reset(seed=5)
    assert np.array_equal(a, b)


def test_a_subset_layout_and_absolute_actions():
    joints = ["l_knee", "r_knee", "l_hip_pitch", "r_hip_pitch"]
    env = FallEnv(scenario(duration_s=0.8), action=joints, action_mode="absolute",
                  observation=["imu_gravity_B/x", "imu_gravity_B/y", "imu_gravity_B/z",
                               "previous_action/l_knee", "time_since_trigger_s"],
                  control_rate_Hz=25)
    assert env.observation_space.shape == (5,) and env.action_space.shape == (4,)
    knee = env.episode.actions.upper[0]
    obs, _ = env.reset(options={"push_N": 300.0, "angle_deg": 0.0})
    assert obs[2] == pytest.approx(-1.0, abs=0.02) and obs[3] == 0.0  # gravity down in B
    obs, *_ = env.step(np.array([1.5, 1.5, -0.6, -0.6], np.float32))
    assert obs[3] == pytest.approx(min(1.5, knee)) and obs[4] == pytest.approx(0.04)
    q = env.episode.sim.state().joint_pos_rad[env.runner.robot.joint_names.index("l_knee")]
    assert q > 0.6  # the knee bends toward 1.5 rad from the standing 0.4 rad in 40 ms


@pytest.mark.parametrize(("kwargs", "field", "words"), [
    ({"observation": ["joint_pos_rad/l_kne"]}, "observation[0]", "no joint 'l_kne'"),
    ({"observation": ["imu_quat_xyzw/q"]}, "observation[0]", "components"),
    ({"observation": ["lidar/x"]}, "observation[0]", "unknown observation entry"),
    ({"action": ["l_knee", "l_knee"]}, "action", "repeat"),
    ({"simulator": "bulletphysics"}, "simulator", "unknown simulator"),
    ({"cost": {"metric_weights": {"peak_force": 1.0}}}, "cost.metric_weights",
     "not a registered metric column"),
    ({"control_rate_Hz": -5.0}, "control_rate_Hz", "greater than 0"),
])
def test_bad_input_is_one_line(kwargs, field, words):
    with pytest.raises(InputError) as exc:
        FallEnv(scenario(), **kwargs)
    assert len(exc.value.lines) == 1
    line = exc.value.lines[0]
    assert f": {field}: " in line and words in line, line


def test_a_bad_scenario_is_one_line(tmp_path):
    with pytest.raises(InputError) as exc:
        FallEnv(scenario(settle_s=-1.0))
    assert exc.value.lines[0].startswith("FallEnv(scenario=...): settle_s: ")
    with pytest.raises(InputError) as exc:
        FallEnv(str(tmp_path / "missing.yaml"))
    assert "missing.yaml: -: file not found" in exc.value.lines[0]


def test_a_control_rate_the_time_step_cannot_keep_is_refused():
    from fallbench.errors import InputError

    with pytest.raises(InputError, match="3000 Hz is not a whole number of 0.001 s"):
        FallEnv(scenario(), control_rate_Hz=3000.0)


@pytest.mark.parametrize("options, words", [
    ({"pushN": 280}, "unknown option(s) pushN"), ({"push_N": -100}, "finite number > 0"),
    ({"push_N": float("nan")}, "finite number > 0"), ({"push_N": "280"}, "(got '280')"),
    ({"angle_deg": 1e9}, "in -360..360"),
])
def test_bad_reset_options_are_one_line(options, words):
    from fallbench.errors import InputError

    env = FallEnv(scenario())
    with pytest.raises(InputError, match=r"reset\(options\)") as info:
        env.reset(seed=0, options=options)
    assert len(info.value.lines) == 1 and words in info.value.lines[0]
    env.close()
