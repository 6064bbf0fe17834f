# The full-size robot's 21 training pushes (scenarios/push_sweep.yaml: 240-360 N in 20 N
# steps for 0.1 s at 0/20/30 deg) scaled to NAO's mass, so that every push gives NAO the
# same change in CoM velocity as it gives the 55 kg robot (0.44-0.65 m/s): F_nao =
# F_fullsize x 5.19535 / 55. The fall is detected when the push ends, as for the
# full-size robot. Without fall control, NAO does not fall from the three weakest
# sideways pushes (22.67 N at 20 and 30 deg, 24.56 N at 30 deg) and falls slowly (over
# 1-2 s) from the other weak ones: NAO's feet are larger for its height.
#   fallbench learn scenarios/nao_push_sweep.yaml --merge
#   fallbench run scenarios/nao_push_sweep.yaml      # table1_<engine>.md, nao.md
name: nao_push_sweep
description: Paper's 21 training pushes scaled to NAO's mass; none, initial and learned tripod
robot: nao
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - {name: tripod, label: tripod_initial, params: {parameters: initial}}
  - tripod                 # learned parameters (robots/nao/stores/tripod-nao-<engine>.json)
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [22.67, 24.56, 26.45, 28.34, 30.23, 32.12, 34.01]
  angles_deg: [0, 20, 30]
learning:
  controller: tripod
  learner: cma
  trials: 30
  cost:
    alpha: 1.0
    beta: 1.0
    other_weight: 1.0
    peak: 10ms
    penalty_N: 500.0      # Gamma, scaled to NAO's impact forces (a tenth of fullsize's)
    com_threshold_m: 0.133 # half of NAO's standing CoM height (0.266 m), the tripod check
    # Gamma also for a trunk, pelvis or head contact: NAO's head hits at 40-100 N, too
    # little beside its hand forces to rule such a landing out by force alone.
    body_contact_penalty: true
  scales:                 # normalisation of the learned parameters, for NAO's size
    step_x_m: 0.02
    step_y_m: 0.02
    left_shoulder_pitch_deg: 10.0
    left_shoulder_roll_deg: 10.0
    right_shoulder_pitch_deg: 10.0
    right_shoulder_roll_deg: 10.0
report:
  write: [trunk]          # <robot>.md: the trunk IMU's peak per controller (Fig. 13)
