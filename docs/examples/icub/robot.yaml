name: icub
description: iCub (reduced, 29 dof), from example-robot-data
urdf: {package: example-robot-data, path: robots/icub_description/robots/icub_reduced.urdf}
collision_from_visual: {l_foot: box, r_foot: box}
total_mass_kg: 28.346871
roles:
  trunk: chest
  pelvis: root_link
  head: head
  left_foot: l_foot
  right_foot: r_foot
  left_hand: l_wrist_1
  right_hand: r_wrist_1
  left_knee: l_lower_leg
  right_knee: r_lower_leg
  imu: imu_frame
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
signs:
  hip_pitch: 1
  hip_roll: 1
  hip_yaw: 1
  knee: -1
  ankle_pitch: 1
  ankle_roll: 1
  shoulder_pitch: -1
  shoulder_roll: 1
  shoulder_yaw: -1
  elbow: 1
  waist_pitch: 1
  waist_roll: 1
  waist_yaw: -1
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
gains:
  left_leg: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 3.0}
  right_leg: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 3.0}
  waist: {kp_Nm_per_rad: 300.0, kd_Nms_per_rad: 3.0}
  left_arm: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.3}
  right_arm: {kp_Nm_per_rad: 30.0, kd_Nms_per_rad: 0.3}
