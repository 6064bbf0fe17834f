# The Tripod Fall paper's training set (section III-A, Table I): 21 pushes of 0.1 s
# from behind at the trunk's centre of mass, 240-360 N in 20 N steps, at 0/20/30 deg
# (from the forward direction, clockwise seen from the top).
name: push_sweep
description: Paper's 21 training pushes on the full-size humanoid
robot: fullsize
simulators: [mujoco]
controllers:
  - none
  - limp
  - knee
  - {name: tripod, label: tripod_initial, params: {parameters: initial}}
  - tripod                 # learned parameters (robots/fullsize/stores/tripod-fullsize-mujoco.json)
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 260, 280, 300, 320, 340, 360]
  angles_deg: [0, 20, 30]
# `fallbench learn scenarios/push_sweep.yaml` learns the tripod parameters on MuJoCo,
# every push cold with 60 trials as scenarios/learn_tripod_60.yaml (the learners are
# compared on it: README, "Learning runs"); the shipped stores come from the faster
# recipe of scenarios/learn_tripod.yaml.
learning:
  learner: cma
  trials: 60
  cost: {ke_weight_N_per_J: 30.0, com_threshold_m: 0.35}
report:                  # the paper's numbers beside ours; its Figs. 9-10 push
  compare_with_paper: true
  focus_push_N: 280
  focus_angle_deg: 0
