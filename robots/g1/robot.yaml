# Unitree G1 (29 dof, 33.3 kg), from the example-robot-data package (not vendored): its
# URDF and meshes are read where pip installed them. The full reference: docs/robots.md.
name: g1
description: 1.32 m, 33.3 kg Unitree G1 (29 dof), from example-robot-data
urdf: {package: example-robot-data, path: robots/g1_description/urdf/g1_29dof_rev_1_0.urdf}
# The G1's feet collide as four 5 mm spheres and its rubber hands not at all: a sole box
# around each foot's visual mesh, and the hands' visual meshes (convex hulls), collide.
collision_from_visual: {left_ankle_roll_link: box, right_ankle_roll_link: box,
                        left_rubber_hand: hull, right_rubber_hand: hull}
total_mass_kg: 33.3411
height_m: 1.31
roles:
  trunk: torso_link
  pelvis: pelvis
  head: head_link              # fixed to the torso (the G1 has no neck joint)
  left_foot: left_ankle_roll_link
  right_foot: right_ankle_roll_link
  left_hand: left_wrist_pitch_link   # the wrist (pitch, yaw) and the rubber hand
  right_hand: right_wrist_pitch_link
  left_knee: left_knee_link
  right_knee: right_knee_link
  imu: imu_in_torso
joints:
  left_leg: {hip_pitch: left_hip_pitch_joint, hip_roll: left_hip_roll_joint,
             hip_yaw: left_hip_yaw_joint, knee: left_knee_joint,
             ankle_pitch: left_ankle_pitch_joint, ankle_roll: left_ankle_roll_joint}
  right_leg: {hip_pitch: right_hip_pitch_joint, hip_roll: right_hip_roll_joint,
              hip_yaw: right_hip_yaw_joint, knee: right_knee_joint,
              ankle_pitch: right_ankle_pitch_joint, ankle_roll: right_ankle_roll_joint}
  waist: {yaw: waist_yaw_joint, roll: waist_roll_joint, pitch: waist_pitch_joint}
  left_arm: {shoulder_pitch: left_shoulder_pitch_joint, shoulder_roll: left_shoulder_roll_joint,
             shoulder_yaw: left_shoulder_yaw_joint, elbow: left_elbow_joint,
             wrist_roll: left_wrist_roll_joint, wrist_pitch: left_wrist_pitch_joint,
             wrist_yaw: left_wrist_yaw_joint}
  right_arm: {shoulder_pitch: right_shoulder_pitch_joint,
              shoulder_roll: right_shoulder_roll_joint, shoulder_yaw: right_shoulder_yaw_joint,
              elbow: right_elbow_joint, wrist_roll: right_wrist_roll_joint,
              wrist_pitch: right_wrist_pitch_joint, wrist_yaw: right_wrist_yaw_joint}
signs:
  hip_pitch: -1
  hip_roll: {left: 1, right: -1}
  knee: 1
  ankle_pitch: 1
  shoulder_pitch: -1
  shoulder_roll: {left: 1, right: -1}
  elbow: -1            # at 0 the elbow is bent 82.5 deg; +1.441 rad is straight
  waist_pitch: 1
straight_arms_rad:     # the arms hanging straight down
  left_shoulder_pitch_joint: 0.089
  left_shoulder_roll_joint: -0.028
  left_elbow_joint: 1.441
  right_shoulder_pitch_joint: 0.089
  right_shoulder_roll_joint: 0.028
  right_elbow_joint: 1.441
standing_posture_rad:  # slightly bent knees, feet flat, arms hanging a little outward
  left_hip_pitch_joint: -0.2
  left_knee_joint: 0.4
  left_ankle_pitch_joint: -0.2
  right_hip_pitch_joint: -0.2
  right_knee_joint: 0.4
  right_ankle_pitch_joint: -0.2
  left_shoulder_roll_joint: 0.15
  right_shoulder_roll_joint: -0.15
  left_elbow_joint: 1.2
  right_elbow_joint: 1.2
gains:                 # within the effort limits (legs 35-139 N m, arms 25, wrists 5)
  left_leg: {kp_Nm_per_rad: 600.0, kd_Nms_per_rad: 4.0}
  right_leg: {kp_Nm_per_rad: 600.0, kd_Nms_per_rad: 4.0}
  waist: {kp_Nm_per_rad: 400.0, kd_Nms_per_rad: 4.0}
  left_arm: {kp_Nm_per_rad: 60.0, kd_Nms_per_rad: 0.6}
  right_arm: {kp_Nm_per_rad: 60.0, kd_Nms_per_rad: 0.6}
  left_ankle_pitch_joint: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 1.0}
  left_ankle_roll_joint: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 1.0}
  right_ankle_pitch_joint: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 1.0}
  right_ankle_roll_joint: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 1.0}
  left_wrist_pitch_joint: {kp_Nm_per_rad: 10.0, kd_Nms_per_rad: 0.05}
  left_wrist_yaw_joint: {kp_Nm_per_rad: 10.0, kd_Nms_per_rad: 0.05}
  right_wrist_pitch_joint: {kp_Nm_per_rad: 10.0, kd_Nms_per_rad: 0.05}
  right_wrist_yaw_joint: {kp_Nm_per_rad: 10.0, kd_Nms_per_rad: 0.05}
# The G1's shoulders (25 N m) and waist (35 N m) are weak for its mass: its legs lock
# when a hand lands rather than at the swing-foot touchdown, the trunk bend going on
# until then (with the lock at touchdown 2 real tripods of 21 on MuJoCo, against 17).
# Its arms are pointed at the paper's shoulder angles (shoulder_angles: trunk, the
# default: as joint offsets its tilted shoulders put them 19.6 deg inward, the hands
# 0.21 m apart instead of 0.44 m) and compliant from the first hand touchdown. Learned
# afresh on MuJoCo with the sweep's settings (2026-12-25; docs/robots.md): joint offsets
# 9 real tripods of 21, pointed 17, pointed and compliant 19 (60 trials, no stop: 21).
# Its motion is gentler than the sized one: no sideways weight shift (the sized 4 cm in
# 0.06 s rolled its stance ankle), the trunk bent over 0.45 s (over the 0.28 s swing it
# hops), by the hips alone (waist: held), and the elbows bent 37.5 deg: learned afresh
# on MuJoCo 21 real tripods at 0.336x none's 10 ms peak, against 21 at 0.447x before.
controllers:
  tripod: {leg_lock: hands, initial_step_fraction_x: 1.9, initial_step_fraction_y: 0.9,
           initial_shoulder_pitch_deg: 37.5, arms: compliant, compliant_elbow_deg: 37.5,
           weight_shift_m: 0.0, trunk_bend_s: 0.45, waist: held}
  # Its directional stores were learned with the shoulder angles as joint offsets.
  directional: {shoulder_angles: joints}
