# Which metrics converge as the time step shrinks, on each engine?
# `fallbench run scenarios/timestep_study.yaml && fallbench compare results/timestep_study`
name: timestep_study
description: none and limp at 280 N, 0 deg, at 2, 1, 0.5 and 0.25 ms on every engine
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers: [none, limp]
timestep_s: [0.002, 0.001, 0.0005, 0.00025]
settle_s: 0.5
duration_s: 2.5
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [280]
  angles_deg: [0]
