"""Generate ``fullsize.urdf``: a 1.3 m, 55 kg humanoid close to the Tripod Fall paper's.

Run ``python robots/fullsize/build_urdf.py`` after editing the tables below; the URDF is
committed so that nothing has to be generated at run time.

Frames: x forward, y left, z up; every joint frame is parallel to the pelvis frame at
the zero posture. Inertias are those of the solid collision shape of the link's mass
(or of a small sphere for the compact motor links, which have no collision shape).
Sign conventions (the same axes on both sides, as on NAO):
  pitch joints turn about +y: a positive hip/shoulder pitch swings the limb backward,
  a positive knee angle bends the knee, a negative elbow angle brings the forearm up;
  roll joints turn about +x: positive moves a left limb outward, a right limb inward.
"""

from __future__ import annotations

from pathlib import Path

from fallbench_robots.urdf_builder import Joint, Link, Shape, build_urdf

HERE = Path(__file__).resolve().parent

MOTOR = Shape("sphere", (0.04,))  # compact motor links: inertia only, no collision
X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)

LINKS = [
    Link("pelvis", 8.0, Shape("box", (0.20, 0.26, 0.14), (0.0, 0.0, 0.03))),
    Link("torso", 17.0, Shape("box", (0.20, 0.30, 0.32), (0.0, 0.0, 0.18))),
    Link("head", 3.0, Shape("sphere", (0.095,), (0.0, 0.0, 0.095))),
]
JOINTS = [
    Joint("waist_fixed", "fixed", "pelvis", "torso", (0.0, 0.0, 0.10)),
    Joint("neck_fixed", "fixed", "torso", "head", (0.0, 0.0, 0.36)),
]

for side, s in (("l", 1.0), ("r", -1.0)):
    out = (-0.4, 0.8) if s > 0 else (-0.8, 0.4)  # hip roll: outward is positive on the left
    LINKS += [
        Link(f"{side}_hip_yaw_link", 0.8, MOTOR, collides=False),
        Link(f"{side}_hip_roll_link", 0.8, MOTOR, collides=False),
        Link(f"{side}_thigh", 4.0, Shape("cylinder", (0.06, 0.30), (0.0, 0.0, -0.15))),
        Link(f"{side}_shank", 2.8, Shape("cylinder", (0.05, 0.30), (0.0, 0.0, -0.15))),
        Link(f"{side}_ankle_link", 0.5, MOTOR, collides=False),
        Link(f"{side}_foot", 1.1, Shape("box", (0.19, 0.11, 0.04), (0.01, 0.0, -0.05))),
    ]
    JOINTS += [
        Joint(f"{side}_hip_yaw", "revolute", "pelvis", f"{side}_hip_yaw_link",
              (0.0, s * 0.085, 0.0), Z, -0.8, 0.8, 100.0, 6.0, 0.5),
        Joint(f"{side}_hip_roll", "revolute", f"{side}_hip_yaw_link", f"{side}_hip_roll_link",
              (0.0, 0.0, 0.0), X, *out, 150.0, 6.0, 0.5),
        Joint(f"{side}_hip_pitch", "revolute", f"{side}_hip_roll_link", f"{side}_thigh",
              (0.0, 0.0, 0.0), Y, -2.0, 0.6, 200.0, 7.0, 0.5),
        Joint(f"{side}_knee", "revolute", f"{side}_thigh", f"{side}_shank",
              (0.0, 0.0, -0.30), Y, 0.0, 2.4, 250.0, 8.0, 0.5),
        Joint(f"{side}_ankle_pitch", "revolute", f"{side}_shank", f"{side}_ankle_link",
              (0.0, 0.0, -0.30), Y, -1.0, 0.8, 150.0, 8.0, 0.5),
        Joint(f"{side}_ankle_roll", "revolute", f"{side}_ankle_link", f"{side}_foot",
              (0.0, 0.0, 0.0), X, -0.4, 0.4, 100.0, 6.0, 0.5),
    ]

for side, s in (("l", 1.0), ("r", -1.0)):
    arm_out = (-0.3, 2.8) if s > 0 else (-2.8, 0.3)
    LINKS += [
        Link(f"{side}_shoulder_link", 0.5, MOTOR, collides=False),
        Link(f"{side}_upper_arm", 1.6, Shape("cylinder", (0.045, 0.24), (0.0, 0.0, -0.12))),
        Link(f"{side}_forearm", 1.0, Shape("cylinder", (0.04, 0.20), (0.0, 0.0, -0.10))),
        Link(f"{side}_hand", 0.4, Shape("sphere", (0.045,), (0.0, 0.0, -0.05))),
    ]
    JOINTS += [
        Joint(f"{side}_shoulder_pitch", "revolute", "torso", f"{side}_shoulder_link",
              (0.0, s * 0.19, 0.30), Y, -3.0, 1.2, 80.0, 6.0, 0.2),
        Joint(f"{side}_shoulder_roll", "revolute", f"{side}_shoulder_link",
              f"{side}_upper_arm", (0.0, 0.0, 0.0), X, *arm_out, 80.0, 6.0, 0.2),
        Joint(f"{side}_elbow", "revolute", f"{side}_upper_arm", f"{side}_forearm",
              (0.0, 0.0, -0.24), Y, -2.4, 0.0, 50.0, 8.0, 0.1),
        Joint(f"{side}_wrist", "revolute", f"{side}_forearm", f"{side}_hand",
              (0.0, 0.0, -0.22), Y, -1.2, 1.2, 20.0, 8.0, 0.1),
    ]


def build() -> str:
    return build_urdf("fullsize", LINKS, JOINTS)


if __name__ == "__main__":
    (HERE / "fullsize.urdf").write_text(build())
    print(f"wrote {HERE / 'fullsize.urdf'}")
