"""Generate ``nao.urdf``: the Aldebaran NAO H25 (V4.0), written for fallbench.

Run ``python robots/nao/build_urdf.py`` after editing the tables below; the URDF is
committed so that nothing has to be generated at run time.

Sources: the published NAO H25 facts in ``docs/nao_h25_facts.md`` (link offsets,
link masses, joint ranges, effort and velocity limits). Geometry is box, cylinder and
sphere only. The reference gives no inertia tensors or link CoMs: every link's CoM sits
at the centre of its collision shape and its inertia is that of the solid shape of its
mass; the small motor links (no collision shape) get the inertia of a 15 mm sphere.

Frames: x forward, y left, z up; the root is the torso at NAO's torso frame; every joint
frame is parallel to the torso frame at the zero posture.

Conventions: the same as ``robots/fullsize`` so that the fall controllers drive both
robots with the same code, which makes three joints differ from the real NAO by a fixed
offset or sign (``q_fallbench`` in terms of the real NAO's ``q_nao``):

- ShoulderPitch turns about +y with the arm hanging at 0 (the real NAO's arm points
  forward at 0): ``q = q_nao - 90 deg`` on both sides. Positive swings the arm backward,
  so ``-90 deg`` points it forward (the tripod controller's ``-(90 deg + pitch)``).
- ShoulderRoll turns about +x (with the arm hanging, that is the real NAO's roll axis):
  positive moves a left arm outward and a right arm inward, as on NAO.
- ElbowRoll (the elbow's flexion) turns about +y on both sides, like fullsize's elbow:
  negative brings the forearm forward, ``[-88.5, -2] deg`` on both sides
  (left ``q = q_nao``, right ``q = -q_nao``). Its flexion plane is sagittal at
  ElbowYaw = 0, which is the real NAO's ElbowYaw = -90 deg (left) / +90 deg (right).
- ElbowYaw and WristYaw turn about +z (the upper-arm and forearm axes with the arm
  hanging), the same axis on both sides like fullsize's hip yaw: left ElbowYaw
  ``q = -(q_nao + 90 deg)``, right ``q = -(q_nao - 90 deg)``; WristYaw ``q = -q_nao``.
- Leg joints and head joints are the real NAO's: pitch about +y (positive hip pitch
  swings the leg backward, positive knee bends, positive ankle pitch lowers the toes),
  roll about +x (positive moves a left limb outward, a right limb inward).
- HipYawPitch keeps the real NAO's axis, 45 deg in the y-z plane: (0, 1, -1)/sqrt 2 on
  the left and (0, 1, 1)/sqrt 2 on the right, so equal angles on the two joints move the
  legs mirror-symmetrically, as NAO's single shared motor does. The model has two
  independent joints (see robot.yaml for why and how they are kept equal).

Effort and velocity limits are the public URDF's; it lists none for the head and the
ankle roll, which here take those of the joints with the same motor and gearing on
NAO: HeadYaw as ElbowYaw, HeadPitch as ElbowRoll, AnkleRoll as HipRoll.
"""

from __future__ import annotations

import math
from pathlib import Path

from fallbench_robots import urdf_builder
from fallbench_robots.urdf_builder import Link, Shape, build_urdf

HERE = Path(__file__).resolve().parent


def Joint(name, type, parent, child, xyz, axis=(0.0, 1.0, 0.0), lower_deg=0.0,  # noqa: N802
          upper_deg=0.0, effort_Nm=0.0, velocity_radps=0.0, damping_Nms=0.0):
    """A joint whose range is given in degrees, as NAO's documentation gives it."""
    return urdf_builder.Joint(name, type, parent, child, xyz, axis, math.radians(lower_deg),
                              math.radians(upper_deg), effort_Nm, velocity_radps, damping_Nms)


MOTOR = Shape("sphere", (0.015,))  # compact motor links: inertia only, no collision
X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
S2 = math.sqrt(0.5)

# Link offsets, m (NAO H25 "links" page).
NECK_OFFSET_Z = 0.1265
SHOULDER_OFFSET_Y, SHOULDER_OFFSET_Z = 0.098, 0.100
UPPER_ARM_LENGTH, ELBOW_OFFSET_Y = 0.105, 0.015
LOWER_ARM_LENGTH = 0.05595
HAND_OFFSET_X, HAND_OFFSET_Z = 0.05775, 0.01231
HIP_OFFSET_Y, HIP_OFFSET_Z = 0.050, 0.085
THIGH_LENGTH, TIBIA_LENGTH, FOOT_HEIGHT = 0.100, 0.1029, 0.04519

# Effort (N m) and velocity (rad/s) limits by motor and gearing.
HIP_A = (3.348, 4.16)  # hip yaw-pitch, hip roll (and ankle roll)
LEG_B = (3.023, 6.40)  # hip pitch, knee, ankle pitch
SHOULDER_PITCH = (1.329, 8.27)
SHOULDER_ROLL = (1.78, 7.19)
ELBOW_YAW = (1.547, 8.27)  # and head yaw
ELBOW_ROLL = (1.532, 7.19)  # and head pitch
WRIST_YAW = (0.41, 24.6)
# Viscous joint damping, N m s/rad (small: NAO's gearboxes are back-drivable enough
# to fall limp; the PD's kd does the real damping).
LEG_DAMPING, ARM_DAMPING = 0.02, 0.005

# The torso body (1.04956 kg) is split into two rigidly joined links: the upper trunk
# (torso) and the hip block (pelvis), each with its own box, so that landing on the
# chest and landing on the hips show up as separate contacts. Masses by box volume.
TORSO_BOX = Shape("box", (0.10, 0.14, 0.14), (0.0, 0.0, 0.05))  # z -0.02 .. 0.12
PELVIS_BOX = Shape("box", (0.09, 0.14, 0.05), (0.0, 0.0, 0.04))  # hip axes +0.015 .. 0.065
TORSO_MASS_KG = 1.04956  # kg, torso body, both links together
_VOLUMES = [math.prod(box.size) for box in (TORSO_BOX, PELVIS_BOX)]
PELVIS_MASS_KG = round(TORSO_MASS_KG * _VOLUMES[1] / sum(_VOLUMES), 5)  # kg
LINKS = [
    Link("torso", TORSO_MASS_KG - PELVIS_MASS_KG, TORSO_BOX),
    Link("pelvis", PELVIS_MASS_KG, PELVIS_BOX),
    Link("neck", 0.06442, MOTOR, collides=False),
    Link("head", 0.60533, Shape("sphere", (0.065,), (0.0, 0.0, 0.0495))),
]
JOINTS = [
    Joint("pelvis_fixed", "fixed", "torso", "pelvis", (0.0, 0.0, -HIP_OFFSET_Z)),
    Joint("HeadYaw", "revolute", "torso", "neck", (0.0, 0.0, NECK_OFFSET_Z), Z,
          -119.5, 119.5, *ELBOW_YAW, ARM_DAMPING),
    Joint("HeadPitch", "revolute", "neck", "head", (0.0, 0.0, 0.0), Y,
          -38.5, 29.5, *ELBOW_ROLL, ARM_DAMPING),
]

for side, s in (("l", 1.0), ("r", -1.0)):
    S = side.upper()
    hip_roll = (-21.74, 45.29) if s > 0 else (-45.29, 21.74)
    ankle_roll = (-22.79, 44.06) if s > 0 else (-44.06, 22.79)
    LINKS += [
        Link(f"{side}_hip_yaw_pitch_link", 0.06981, MOTOR, collides=False),
        Link(f"{side}_hip_roll_link", 0.13053, MOTOR, collides=False),
        Link(f"{side}_thigh", 0.38968,
             Shape("cylinder", (0.035, THIGH_LENGTH), (0.0, 0.0, -THIGH_LENGTH / 2))),
        Link(f"{side}_shank", 0.29142,
             Shape("cylinder", (0.032, TIBIA_LENGTH), (0.0, 0.0, -TIBIA_LENGTH / 2))),
        Link(f"{side}_ankle_link", 0.13416, MOTOR, collides=False),
        # Sole 0.16 m x 0.09 m, from 6 cm behind to 10 cm ahead of the ankle axis.
        Link(f"{side}_foot", 0.16184,
             Shape("box", (0.16, 0.09, 0.03), (0.02, 0.0, -FOOT_HEIGHT + 0.015))),
    ]
    JOINTS += [
        Joint(f"{S}HipYawPitch", "revolute", "torso", f"{side}_hip_yaw_pitch_link",
              (0.0, s * HIP_OFFSET_Y, -HIP_OFFSET_Z), (0.0, S2, -s * S2),
              -65.62, 42.44, *HIP_A, LEG_DAMPING),
        Joint(f"{S}HipRoll", "revolute", f"{side}_hip_yaw_pitch_link", f"{side}_hip_roll_link",
              (0.0, 0.0, 0.0), X, *hip_roll, *HIP_A, LEG_DAMPING),
        Joint(f"{S}HipPitch", "revolute", f"{side}_hip_roll_link", f"{side}_thigh",
              (0.0, 0.0, 0.0), Y, -88.0, 27.73, *LEG_B, LEG_DAMPING),
        Joint(f"{S}KneePitch", "revolute", f"{side}_thigh", f"{side}_shank",
              (0.0, 0.0, -THIGH_LENGTH), Y, -5.29, 121.04, *LEG_B, LEG_DAMPING),
        Joint(f"{S}AnklePitch", "revolute", f"{side}_shank", f"{side}_ankle_link",
              (0.0, 0.0, -TIBIA_LENGTH), Y, -68.15, 52.86, *LEG_B, LEG_DAMPING),
        Joint(f"{S}AnkleRoll", "revolute", f"{side}_ankle_link", f"{side}_foot",
              (0.0, 0.0, 0.0), X, *ankle_roll, *HIP_A, LEG_DAMPING),
    ]

for side, s in (("l", 1.0), ("r", -1.0)):
    S = side.upper()
    shoulder_roll = (-18.0, 76.0) if s > 0 else (-76.0, 18.0)
    elbow_yaw = (-209.5, 29.5) if s > 0 else (-29.5, 209.5)
    LINKS += [
        Link(f"{side}_shoulder_link", 0.07504, MOTOR, collides=False),
        Link(f"{side}_upper_arm", 0.15777, Shape("cylinder", (0.025, 0.09), (0.0, 0.0, -0.055))),
        Link(f"{side}_elbow_link", 0.06483, MOTOR, collides=False),
        Link(f"{side}_forearm", 0.07761,
             Shape("cylinder", (0.022, LOWER_ARM_LENGTH), (0.0, 0.0, -LOWER_ARM_LENGTH / 2))),
        # The hand centre: 57.75 mm along the forearm, 12.31 mm toward the body.
        Link(f"{side}_hand", 0.18533,
             Shape("sphere", (0.028,), (0.0, -s * HAND_OFFSET_Z, -HAND_OFFSET_X))),
    ]
    JOINTS += [
        Joint(f"{S}ShoulderPitch", "revolute", "torso", f"{side}_shoulder_link",
              (0.0, s * SHOULDER_OFFSET_Y, SHOULDER_OFFSET_Z), Y, -209.5, 29.5,
              *SHOULDER_PITCH, ARM_DAMPING),
        Joint(f"{S}ShoulderRoll", "revolute", f"{side}_shoulder_link", f"{side}_upper_arm",
              (0.0, 0.0, 0.0), X, *shoulder_roll, *SHOULDER_ROLL, ARM_DAMPING),
        Joint(f"{S}ElbowYaw", "revolute", f"{side}_upper_arm", f"{side}_elbow_link",
              (0.0, s * ELBOW_OFFSET_Y, -UPPER_ARM_LENGTH), Z, *elbow_yaw, *ELBOW_YAW,
              ARM_DAMPING),
        Joint(f"{S}ElbowRoll", "revolute", f"{side}_elbow_link", f"{side}_forearm",
              (0.0, 0.0, 0.0), Y, -88.5, -2.0, *ELBOW_ROLL, ARM_DAMPING),
        Joint(f"{S}WristYaw", "revolute", f"{side}_forearm", f"{side}_hand",
              (0.0, 0.0, -LOWER_ARM_LENGTH), Z, -104.5, 104.5, *WRIST_YAW, ARM_DAMPING),
    ]


def build() -> str:
    # Exact unit axes (17 digits) for the 45 deg hip yaw-pitch axes.
    return build_urdf("nao", LINKS, JOINTS, axis_digits=17, mass_format=".6g")


if __name__ == "__main__":
    (HERE / "nao.urdf").write_text(build())
    print(f"wrote {HERE / 'nao.urdf'}")
