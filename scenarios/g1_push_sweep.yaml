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
  - tripod                 # learned (robots/g1/stores/tripod_compliant-g1-<engine>.json)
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
  # The tripod's eight (six and the compliant arms' two: robots/g1/robot.yaml). Each push
  # is learned on MuJoCo first; PyBullet and DART start from its best values (trial 1).
  # 60 trials without a stop rule (40 with a stop after 10 trials under 1 % learned
  # fewer real tripods), then the neighbour check: each push tries its neighbours' best
  # values (on MuJoCo it mended 157.61 N at 20 deg, 0.504x `none`'s 10 ms peak -> 0.388x).
  trials: 60
  warm_start: first_simulator
  neighbour_check: true
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    body_contact_penalty: true   # Gamma also for a trunk, pelvis or head contact
    # com_threshold: half the CoM height at the push start (the default)
