name: _talos_dir_mj
description: pushes from 12 directions on the PAL Talos, scaled to its mass, three
  engines
robot: talos
simulators:
- mujoco
controllers:
- none
- limp
- knee
- tripod
- directional
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N:
  - 492.39
  - 615.49
  - 738.59
  angles_deg:
  - 0
  - 30
  - 60
  - 90
  - 120
  - 150
  - 180
  - 210
  - 240
  - 270
  - 300
  - 330
report:
  focus_push_N: 615.49
  focus_angle_deg: 0
  skip:
  - table1
