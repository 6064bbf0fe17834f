# The boundary of the momentum controller's `auto` (docs/momentum.md, "The switching
# rule"): the largest pushes it must recover (220 N, which the 25 N grid of
# momentum_sweep.yaml does not have) and the smallest of the paper's falls (240 N), at
# 0, 20 and 30 deg, 0.1 s at the trunk's centre of mass, on the full-size robot.
# `fallbench run scenarios/momentum_boundary.yaml` (36 episodes, about 1 min on 2 cores):
# 220 N balances, 240 N lands a real tripod, on every engine.
name: momentum_boundary
description: momentum auto at its boundary, 220 N (recover) and 240 N (tripod)
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - {name: momentum, label: momentum_auto, params: {mode: auto, parameters: initial}}
  - {name: momentum, label: momentum_auto_learned, params: {mode: auto}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 2.5
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [220, 240]
  angles_deg: [0, 20, 30]
