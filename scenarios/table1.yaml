# The paper's Table I on every engine: no control, the tripod at its initial parameters
# and at the parameters learned on that engine (robots/fullsize/stores/tripod-fullsize-<engine>.json,
# from `fallbench learn scenarios/learn_tripod.yaml`), over the 21 training pushes.
#   fallbench run scenarios/table1.yaml   # writes table1_<engine>.md/.csv
name: table1
description: Table I (none / initial / learned tripod) on MuJoCo, PyBullet and DART
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - {name: tripod, label: tripod_initial, params: {parameters: initial}}
  - {name: tripod, label: tripod, params: {parameters: learned}}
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
report:                  # the paper's numbers beside ours; its Figs. 9-10 push
  compare_with_paper: true
  focus_push_N: 280
  focus_angle_deg: 0
