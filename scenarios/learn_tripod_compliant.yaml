# The tripod with compliant arms (the paper's future work, section V: "the remaining
# impact force is still large enough to cause damage to the robot's hands and arms"):
# the elbows reach out bent (compliant_elbow_deg: 20 deg; at 30 deg the final CoM ended
# under half its standing height on 2-4 pushes per engine), and from the first hand
# touchdown the arms follow a joint impedance about their targets for arm_yield_s, then
# hold. Learned
# per push: the six tripod parameters and the impedance's stiffness and damping (scales
# of the arm gains), eight in all, into robots/fullsize/stores/tripod_compliant-*.json.
#   fallbench learn scenarios/learn_tripod_compliant.yaml
#   fallbench run scenarios/compliant_arms.yaml   # stiff against compliant, 21 pushes
name: learn_tripod_compliant
description: Tripod with compliant arms, eight parameters learned per push on three engines
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - {name: tripod, params: {arms: compliant, compliant_elbow_deg: 20.0}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 260, 280, 300, 320, 340, 360]
  angles_deg: [0, 20, 30]
learning:
  controller: tripod
  controller_params: {arms: compliant, compliant_elbow_deg: 20.0}
  learner: cma
  trials: 40
  # Trial 0 of each push: the robot's stores. Without tripod_compliant stores (move
  # robots/fullsize/stores/tripod_compliant-* aside to reproduce the shipped ones): the
  # stiff tripod's learned six of that engine, the arms at their initial stiffness and
  # damping. Each engine starts from its own stiff store (no warm start from MuJoCo's:
  # the six do not transfer well between engines, README "Sim-to-sim transfer"). With
  # the tripod_compliant stores installed, trial 0 reads them instead: a rerun refines
  # them.
  start: store
  # No stopping rule: with it (10 trials under 1 %), 15 of 63 pushes stopped on a plateau
  # of Gamma (the CoM too low, or a body contact) before the search left it.
  cost:
    peak: 10ms
    penalty_N: 5000.0
    # Z_thresh: half the CoM height at the push start (the default)
    ke_weight_N_per_J: 30.0      # as scenarios/learn_tripod.yaml
    body_contact_penalty: true   # Gamma also for a trunk, pelvis or head contact
