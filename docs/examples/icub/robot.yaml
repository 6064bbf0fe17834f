# Worked example: the iCub (reduced model, 29 dof, 28.35 kg) from the example-robot-data
# package (not vendored: the URDF and its COLLADA meshes are read where pip installed them).
#   fallbench check-robot docs/examples/icub/robot.yaml      # from the repository root
#
# What fallbench does to its URDF (listed by check-robot):
# - its collision meshes are COLLADA and declare <up_axis>Y_UP: fallbench turns them z up
#   (read as written, as rviz does, every hull lies 90 deg off its limb: thighs and upper
#   arms horizontal, feet across the walking direction);
# - 14 links have zero inertias (the right leg's, the pelvis', the head's): each gets the
#   inertia of a solid box of its mass and collision mesh's size;
# - 17 massless frames (soles, DH frames, the IMU) get 0.01 g each.
name: icub
description: 28.35 kg iCub (reduced, 29 dof), from example-robot-data
urdf: {package: example-robot-data, path: robots/icub_description/robots/icub_reduced.urdf}
# The iCub's root_link x axis points backward: turned 180 deg, the robot faces world +x
# (a push at 0 deg pushes it from behind, as for every robot).
base_yaw_deg: 180
# The feet's collision meshes have flat bottoms, but as convex hulls PyBullet rocks on them
# and the robot tips forward, down by t = 2 s (MuJoCo and DART stand): a box around each
# foot's own collision mesh (6.1 x 15.6 x 6.7 cm) stands on all three.
collision_box: [l_foot, r_foot]
# The URDF's links weigh 28.346871 kg; fallbench gives its 17 massless frames 0.01 g each.
total_mass_kg: 28.347
height_m: 1.04                 # the standing robot, to the top of its head hull
roles:
  trunk: chest                 # after torso_pitch, torso_roll, torso_yaw
  pelvis: root_link
  head: head                   # fixed to the chest (the reduced model's neck joints are fixed)
  left_foot: l_foot            # the link with the foot's collision (l_ankle_2 -> F/T sensor -> l_foot)
  right_foot: r_foot
  left_hand: l_wrist_1         # the wrist (pitch, yaw) and the hand
  right_hand: r_wrist_1
  left_knee: l_lower_leg       # the shank
  right_knee: r_lower_leg
  imu: imu_frame               # on the head
joints:
  left_leg: {hip_pitch: l_hip_pitch, hip_roll: l_hip_roll, hip_yaw: l_hip_yaw, knee: l_knee,
             ankle_pitch: l_ankle_pitch, ankle_roll: l_ankle_roll}
  right_leg: {hip_pitch: r_hip_pitch, hip_roll: r_hip_roll, hip_yaw: r_hip_yaw, knee: r_knee,
              ankle_pitch: r_ankle_pitch, ankle_roll: r_ankle_roll}
  waist: {pitch: torso_pitch, roll: torso_roll, yaw: torso_yaw}
  left_arm: {shoulder_pitch: l_shoulder_pitch, shoulder_roll: l_shoulder_roll,
             shoulder_yaw: l_shoulder_yaw, elbow: l_elbow, wrist_prosup: l_wrist_prosup,
             wrist_pitch: l_wrist_pitch, wrist_yaw: l_wrist_yaw}
  right_arm: {shoulder_pitch: r_shoulder_pitch, shoulder_roll: r_shoulder_roll,
              shoulder_yaw: r_shoulder_yaw, elbow: r_elbow, wrist_prosup: r_wrist_prosup,
              wrist_pitch: r_wrist_pitch, wrist_yaw: r_wrist_yaw}
  # no head group: neck_pitch, neck_roll and neck_yaw are fixed joints in icub_reduced.urdf
# Measured with pinocchio (each joint +0.3 rad from q = 0, the robot's forward = world -x,
# its left = world -y); the iCub's joints turn alike on both sides, so every sign is one
# number. The URDF limits agree where they are telling: knee [-2.18, 0.40] (flexion
# negative), shoulder_pitch [-1.66, 0.09] (raised forward negative), shoulder_roll
# [0, 2.81] (outward positive), elbow [0.10, 1.85] (flexion positive).
signs:
  hip_pitch: 1         # the knee 6.6 cm forward
  hip_roll: 1          # the ankle 12.9 cm outward
  hip_yaw: 1           # the toes (sole x axis) turn outward
  knee: -1             # +0.3 moves the ankle 6.3 cm forward: extension
  ankle_pitch: 1       # a point 8 cm ahead of the sole frame 1.6 cm down
  ankle_roll: 1        # a point 4 cm outward on the sole 1.4 cm up
  shoulder_pitch: -1   # +0.3 moves the hand 8.3 cm backward
  shoulder_roll: 1     # the hand 8.3 cm outward
  shoulder_yaw: -1     # elbow at 90 deg: +0.3 moves the hand 4.5 cm inward
  elbow: 1             # the hand 4.1 cm forward, forearm up
  waist_pitch: 1       # torso_pitch: the head 6.9 cm forward
  waist_roll: 1        # torso_roll: the head 6.0 cm to the left
  waist_yaw: -1        # torso_yaw: the left shoulder 3.2 cm forward (a turn to the right)
# straight_arms_rad: none; at q = 0 the hand hangs straight below the shoulder (the elbow's
# lower limit is 0.096 rad, so the standing posture bends it).
# Knees bent 0.4 rad, feet flat: hip flexion 0.2 - knee flexion 0.4 + ankle dorsiflexion
# 0.2 = 0 (both sole frames measured level); the CoM 1.5 cm ahead of the ankle axes.
standing_posture_rad:
  l_hip_pitch: 0.2
  l_knee: -0.4
  l_ankle_pitch: -0.2
  r_hip_pitch: 0.2
  r_knee: -0.4
  r_ankle_pitch: -0.2
  l_shoulder_roll: 0.2
  r_shoulder_roll: 0.2
  l_elbow: 0.4
  r_elbow: 0.4
# Within the effort limits: kp x 0.1 rad stays under every joint's limit (hips 84 N m, hip
# yaw 40, knees 30, ankle pitch 24, ankle roll 11, torso 36-80, shoulders 34-84, elbows 20,
# wrists 0.45-0.65). The URDF also gives every joint <dynamics damping="1">.
gains:
  left_leg: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 3.0}
  right_leg: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 3.0}
  l_hip_yaw: {kp_Nm_per_rad: 200.0, kd_Nms_per_rad: 2.0}
  r_hip_yaw: {kp_Nm_per_rad: 200.0, kd_Nms_per_rad: 2.0}
  l_knee: {kp_Nm_per_rad: 250.0, kd_Nms_per_rad: 2.5}
  r_knee: {kp_Nm_per_rad: 250.0, kd_Nms_per_rad: 2.5}
  l_ankle_pitch: {kp_Nm_per_rad: 200.0, kd_Nms_per_rad: 2.0}
  r_ankle_pitch: {kp_Nm_per_rad: 200.0, kd_Nms_per_rad: 2.0}
  l_ankle_roll: {kp_Nm_per_rad: 100.0, kd_Nms_per_rad: 1.0}
  r_ankle_roll: {kp_Nm_per_rad: 100.0, kd_Nms_per_rad: 1.0}
  waist: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 3.0}
  left_arm: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.3}
  right_arm: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.3}
  l_wrist_prosup: {kp_Nm_per_rad: 2.0, kd_Nms_per_rad: 0.02}
  l_wrist_pitch: {kp_Nm_per_rad: 2.0, kd_Nms_per_rad: 0.02}
  l_wrist_yaw: {kp_Nm_per_rad: 2.0, kd_Nms_per_rad: 0.02}
  r_wrist_prosup: {kp_Nm_per_rad: 2.0, kd_Nms_per_rad: 0.02}
  r_wrist_pitch: {kp_Nm_per_rad: 2.0, kd_Nms_per_rad: 0.02}
  r_wrist_yaw: {kp_Nm_per_rad: 2.0, kd_Nms_per_rad: 0.02}
