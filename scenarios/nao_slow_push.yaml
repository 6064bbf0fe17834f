# The paper's NAO experiment (section IV, Figs. 12-13): a steady, slow push from behind
# tilts the NAO H25 until its trunk IMU leans more than 15 deg; then the fall is
# detected, the push stops and the controller starts. The damage is measured as the
# trunk's IMU acceleration (NAO has no force sensors in its hands), and as the impact
# force, on each engine. Learn the tripod for this push, then run:
#   fallbench learn scenarios/nao_slow_push.yaml --workers 1 --merge
#   fallbench run scenarios/nao_slow_push.yaml
# `run` writes nao.md (the ratios to `none`), plots/fig13_<engine>_trunk_accel.png and
# plots/fig12_<engine>_filmstrip.png.
name: nao_slow_push
description: NAO, slow push from behind until the lean passes 15 deg; none, knee, tripod
robot: nao
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - knee
  - tripod                # learned parameters (robots/nao/stores/tripod-nao-<engine>.json)
timestep_s: 0.001
settle_s: 0.5
duration_s: 4.5           # the lean reaches 15 deg about 2.6 s after the push starts
seed: 0
push:
  body: trunk
  kind: steady            # ramps up and is held until the trigger fires
  rate_Nps: 5.0           # N/s: NAO starts to tip at about 12 N, 2.4 s into the push
  magnitudes_N: [30]      # the ramp's ceiling (never reached before the trigger)
  angles_deg: [0]
trigger:
  kind: lean
  lean_deg: 15            # the paper's threshold (the IMU's tilt from vertical)
learning:
  controller: tripod
  learner: cma
  trials: 40
  cost:
    alpha: 1.0
    beta: 1.0
    other_weight: 1.0
    peak: 10ms
    penalty_N: 500.0      # Gamma, scaled to NAO's impact forces (a tenth of fullsize's)
    com_threshold_m: 0.13 # half of NAO's standing CoM height (0.266 m)
  scales:                 # normalisation of the learned parameters, for NAO's size
    step_x_m: 0.02
    step_y_m: 0.02
    left_shoulder_pitch_deg: 10.0
    left_shoulder_roll_deg: 10.0
    right_shoulder_pitch_deg: 10.0
    right_shoulder_roll_deg: 10.0
report:
  write: [trunk]          # <robot>.md: the trunk IMU's peak per controller (Fig. 13)
