# The same pushes on all three engines, side by side.
# `fallbench run scenarios/cross_engine.yaml && fallbench compare results/cross_engine`
name: cross_engine
description: none and limp on MuJoCo, PyBullet and DART, 240-360 N at 0 and 30 deg
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers: [none, limp]
timestep_s: 0.001
settle_s: 0.5
duration_s: 2.5
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 280, 320, 360]
  angles_deg: [0, 30]
