# The momentum-based controller (docs/momentum.md; Yun & Goswami 2011, sec. II.A, Fig. 3)
# in each fixed regime and in auto, beside no fall control: pushes of 50-400 N in 25 N
# steps at 0, 20 and 30 deg, 0.1 s at the trunk's centre of mass, on the full-size robot.
# `fallbench run scenarios/momentum_sweep.yaml` (the whole sweep: 15 x 3 x 6 x 3 = 810
# episodes; pass a smaller copy while developing).
name: momentum_sweep
description: momentum controller (balance, step, tripod, auto) against none, 50-400 N
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - {name: momentum, label: momentum_balance, params: {mode: balance}}
  - {name: momentum, label: momentum_step, params: {mode: step}}
  - {name: momentum, label: momentum_tripod, params: {mode: tripod, parameters: initial}}
  - {name: momentum, label: momentum_auto, params: {mode: auto, parameters: initial}}
  - {name: momentum, label: momentum_auto_learned, params: {mode: auto}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 2.5
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [50, 75, 100, 125, 150, 175, 200, 225, 250, 275, 300, 325, 350, 375, 400]
  angles_deg: [0, 20, 30]
