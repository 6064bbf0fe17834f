# PAL Talos, the reduced model (32 dof, 90.3 kg), from the example-robot-data package (not
# vendored): its URDF and meshes are read where pip installed them. Reference: docs/robots.md.
name: talos
description: 1.69 m, 90.3 kg PAL Talos (reduced, 32 dof), from example-robot-data
urdf: {package: example-robot-data, path: robots/talos_data/robots/talos_reduced.urdf}
# A sole box around each foot's visual mesh (a convex hull touches the floor at one point
# per step in PyBullet, and the robot rocks).
collision_from_visual: {leg_left_6_link: box, leg_right_6_link: box}
total_mass_kg: 90.2722
height_m: 1.69
roles:
  trunk: torso_2_link
  pelvis: base_link
  head: head_2_link
  left_foot: leg_left_6_link     # with the sole frame fixed to it
  right_foot: leg_right_6_link
  left_hand: arm_left_7_link     # the wrist, its force sensor and the gripper
  right_hand: arm_right_7_link
  left_knee: leg_left_4_link
  right_knee: leg_right_4_link
  imu: imu_link
joints:
  left_leg: {hip_yaw: leg_left_1_joint, hip_roll: leg_left_2_joint,
             hip_pitch: leg_left_3_joint, knee: leg_left_4_joint,
             ankle_pitch: leg_left_5_joint, ankle_roll: leg_left_6_joint}
  right_leg: {hip_yaw: leg_right_1_joint, hip_roll: leg_right_2_joint,
              hip_pitch: leg_right_3_joint, knee: leg_right_4_joint,
              ankle_pitch: leg_right_5_joint, ankle_roll: leg_right_6_joint}
  waist: {yaw: torso_1_joint, pitch: torso_2_joint}
  head: {pitch: head_1_joint, yaw: head_2_joint}
  # Talos's first shoulder joint turns about the vertical: with it at -90 deg (left),
  # +90 deg (right), the second one raises the arm forward and the first swings it out.
  left_arm: {shoulder_roll: arm_left_1_joint, shoulder_pitch: arm_left_2_joint,
             shoulder_yaw: arm_left_3_joint, elbow: arm_left_4_joint,
             wrist_yaw: arm_left_5_joint, wrist_roll: arm_left_6_joint,
             wrist_pitch: arm_left_7_joint, gripper: gripper_left_joint}
  right_arm: {shoulder_roll: arm_right_1_joint, shoulder_pitch: arm_right_2_joint,
              shoulder_yaw: arm_right_3_joint, elbow: arm_right_4_joint,
              wrist_yaw: arm_right_5_joint, wrist_roll: arm_right_6_joint,
              wrist_pitch: arm_right_7_joint, gripper: gripper_right_joint}
signs:
  hip_pitch: -1
  hip_roll: {left: 1, right: -1}
  knee: 1
  ankle_pitch: 1
  shoulder_pitch: {left: 1, right: -1}
  shoulder_roll: {left: 1, right: -1}
  elbow: -1            # 0 is straight (its limit)
  waist_pitch: 1
straight_arms_rad:     # hanging straight down, turned so that arm_2 is a pitch joint
  arm_left_1_joint: -1.5708
  arm_right_1_joint: 1.5708
standing_posture_rad:  # "half_sitting", from talos.srdf
  torso_2_joint: 0.006761
  arm_left_1_joint: 0.25847
  arm_left_2_joint: 0.173046
  arm_left_3_joint: -0.0002
  arm_left_4_joint: -0.525366
  arm_left_7_joint: 0.1
  arm_right_1_joint: -0.25847
  arm_right_2_joint: -0.173046
  arm_right_3_joint: 0.0002
  arm_right_4_joint: -0.525366
  arm_right_7_joint: 0.1
  leg_left_3_joint: -0.411354
  leg_left_4_joint: 0.859395
  leg_left_5_joint: -0.448041
  leg_left_6_joint: -0.001708
  leg_right_3_joint: -0.411354
  leg_right_4_joint: 0.859395
  leg_right_5_joint: -0.448041
  leg_right_6_joint: -0.001708
gains:                 # within the effort limits (legs 100-300 N m, arms 3-45, head 4-8)
  left_leg: {kp_Nm_per_rad: 8000.0, kd_Nms_per_rad: 25.0}
  right_leg: {kp_Nm_per_rad: 8000.0, kd_Nms_per_rad: 25.0}
  leg_left_5_joint: {kp_Nm_per_rad: 4000.0, kd_Nms_per_rad: 8.0}
  leg_left_6_joint: {kp_Nm_per_rad: 4000.0, kd_Nms_per_rad: 8.0}
  leg_right_5_joint: {kp_Nm_per_rad: 4000.0, kd_Nms_per_rad: 8.0}
  leg_right_6_joint: {kp_Nm_per_rad: 4000.0, kd_Nms_per_rad: 8.0}
  waist: {kp_Nm_per_rad: 8000.0, kd_Nms_per_rad: 25.0}
  head: {kp_Nm_per_rad: 20.0, kd_Nms_per_rad: 0.2}
  left_arm: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 2.0}
  right_arm: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 2.0}
  arm_left_5_joint: {kp_Nm_per_rad: 15.0, kd_Nms_per_rad: 0.1}
  arm_left_6_joint: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.2}
  arm_left_7_joint: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.2}
  arm_right_5_joint: {kp_Nm_per_rad: 15.0, kd_Nms_per_rad: 0.1}
  arm_right_6_joint: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.2}
  arm_right_7_joint: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.2}
  gripper_left_joint: {kp_Nm_per_rad: 3.0, kd_Nms_per_rad: 0.02}
  gripper_right_joint: {kp_Nm_per_rad: 3.0, kd_Nms_per_rad: 0.02}
# The Talos's long arms and grippers reach the floor before its knees with the knee
# fall's arms raised 1.3 rad (10 of 21 pushes knees first on PyBullet; 0.8 rad: 6 of 6),
# and at 1.9 rad of knee flexion a thigh can touch first (one MuJoCo push; 2.2: none).
controllers:
  knee: {shoulder_flexion_rad: 0.8, knee_rad: 2.2}
  # The Talos's shoulder pitch (arm_2) does not reach behind the body (0 to 2.88 rad of
  # flexion): the backward sit-down's hands never caught it (its learned extension was
  # clipped at 0, the arms hanging). It rolls back with its arms overhead instead.
  directional: {back_arms: overhead, shoulder_angles: joints}
  # Its stores were learned with the shoulder angles as joint offsets (4.4 deg off the
  # paper's arm direction at pitch 37.5, roll 20 deg; fallbench_controllers.arms).
  tripod: {shoulder_angles: joints}
