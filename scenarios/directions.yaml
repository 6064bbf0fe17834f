# Falls in every direction (issue: damage in every direction): pushes from 12 directions
# around the clock, every 30 deg (0: from behind, 90: from the robot's left, 180: from the
# front), on the full-size robot and all three engines. The magnitudes are the paper's
# 240, 300 and 360 N scaled by 1.25: sideways the feet give a wider base, and at 240 N
# from 60-120 deg `none` does not fall (measured on MuJoCo); at 300 N and above it falls
# in every direction.
#   fallbench run scenarios/directions.yaml     # compare/directions.md, plots/directions_*.png
# Controllers built for forward falls (knee, tripod) declare so (their intent's
# push_angles_deg): elsewhere their landings are `not_applicable`, shown as n/a. The
# `directional` controller chooses its landing from the fall's direction.
name: directions
description: pushes from 12 directions on three engines; damage per direction and controller
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - limp
  - knee
  - tripod                # learned parameters (robots/fullsize stores) where it applies
  - directional           # tripod forward, hand and forearm sideways, hands behind backward
  # The same with the sideways and backward angles at their initial values (not learned:
  # scenarios/learn_directional_side.yaml and _backward.yaml learn them).
  - name: directional
    label: directional_fixed
    params: {side_hip_flexion_rad: 0.48, side_knee_rad: 0.8, side_arm_abduction_rad: 1.1,
             side_elbow_flexion_rad: 0.5, back_hip_flexion_rad: 1.4, back_knee_rad: 2.1,
             back_shoulder_flexion_rad: -1.4, back_elbow_flexion_rad: 0.1}
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [300, 375, 450]
  angles_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
report:
  focus_push_N: 375
  focus_angle_deg: 0
  skip: [table1]
