# The three strategies of the paper side by side on every engine: no fall control,
# the knee fall (Fujiwara et al. 2004) and the tripod fall at its initial parameters,
# over the paper's 21 training pushes.
# `fallbench run scenarios/strategies.yaml && fallbench compare results/strategies`
name: strategies
description: none, knee and tripod (initial parameters) on MuJoCo, PyBullet and DART
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - knee
  - {name: tripod, params: {parameters: initial}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 2.5
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 260, 280, 300, 320, 340, 360]
  angles_deg: [0, 20, 30]
report: {focus_push_N: 280, focus_angle_deg: 0}   # the KE column's push (Figs. 9-10)
