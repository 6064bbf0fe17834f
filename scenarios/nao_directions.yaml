# Falls in every direction on the NAO H25 (5.195 kg): scenarios/directions.yaml's pushes (0.1 s
# from 12 directions) scaled to its mass, the same impulse per kg: F = F_55kg x 5.19535 / 55,
# one 75 N step up from directions.yaml's 300, 375 and 450 N: 375, 450 and 525 N. At 300 N
# (28.34 N here, and up to 337.5 N, 31.88 N) `none` does not fall when pushed from the
# front-left or front-right (120 and 240 deg) on any engine; from 375 N on it falls in every
# direction, as directions.yaml asks. Every controller whose roles the
# robot has; the tripod and the directional controller's forward landing read the robot's
# tripod store (robots/nao/stores), its sideways and backward landings their initial angles.
#   fallbench run scenarios/nao_directions.yaml    # compare/directions.md
name: nao_directions
description: pushes from 12 directions on the NAO H25, scaled to its mass, three engines
robot: nao
simulators: [mujoco, pybullet, dart]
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
  magnitudes_N: [35.42, 42.51, 49.59]
  angles_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
report:
  focus_push_N: 35.42
  focus_angle_deg: 0
  skip: [table1]
