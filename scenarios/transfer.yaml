# Sim-to-sim transfer: the tripod parameters learned on each engine, run on every engine.
#   fallbench run scenarios/transfer.yaml   # writes transfer.md (3 x 3 mean ratio to none)
name: transfer
description: Parameters learned on one engine evaluated on the others
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - {name: tripod, label: tripod_from_mujoco, params: {store_engine: mujoco}}
  - {name: tripod, label: tripod_from_pybullet, params: {store_engine: pybullet}}
  - {name: tripod, label: tripod_from_dart, params: {store_engine: dart}}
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
