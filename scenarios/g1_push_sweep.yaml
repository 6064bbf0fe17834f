# The Tripod Fall paper's 21 training pushes (scenarios/push_sweep.yaml: 240-360 N in 20 N
# steps for 0.1 s at 0/20/30 deg on the 55 kg robot) scaled to the Unitree G1 (33.34 kg): every
# push gives the same change in CoM velocity per kg (0.44-0.65 m/s), F = F_55kg x 33.3411 / 55.
# The URDF comes from the example-robot-data package (pip extra `robots`, in `all`).
#   fallbench check-robot g1                    # conformance on the three engines
#   fallbench learn scenarios/g1_push_sweep.yaml --merge
#   fallbench run scenarios/g1_push_sweep.yaml  # table1_<engine>.md per engine
name: g1_push_sweep
description: Paper's 21 training pushes scaled to the Unitree G1 (33.34 kg); none, limp, knee and the tripod
robot: g1
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - limp
  - knee
  - {name: tripod, label: tripod_initial, params: {parameters: initial}}
  - tripod                 # learned parameters (robots/g1/stores/tripod-g1-<engine>.json)
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [145.49, 157.61, 169.74, 181.86, 193.98, 206.11, 218.23]
  angles_deg: [0, 20, 30]
learning:
  controller: tripod
  learner: cma
  trials: 40
  # Each push is learned on MuJoCo first; PyBullet and DART start from its best values
  # (trial 1); a push stops when 10 trials bring under 1 % (after at least 12).
  warm_start: first_simulator
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    body_contact_penalty: true   # Gamma also for a trunk, pelvis or head contact
    # com_threshold: half the CoM height at the push start (the default)
