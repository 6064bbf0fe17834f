# Stiff against compliant arms on the paper's 21 training pushes, three engines, both
# with their learned parameters (scenarios/learn_tripod.yaml and
# scenarios/learn_tripod_compliant.yaml). The comparison (README, docs/damage.md): the
# 10 ms windowed peak hand force, the final CoM against half the standing CoM, and any
# contact the stiff tripod did not have.
#   fallbench run scenarios/compliant_arms.yaml
name: compliant_arms
description: the learned tripod with stiff and with compliant arms, 21 pushes, three engines
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - tripod                                              # stiff arms (the default)
  - {name: tripod, label: tripod_compliant, params: {arms: compliant}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 260, 280, 300, 320, 340, 360]
  angles_deg: [0, 20, 30]
report: {focus_push_N: 280, focus_angle_deg: 0, skip: [table1]}
