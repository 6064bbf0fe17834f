# The pushes between the trained ones, densely: every odd magnitude between the trained
# ones (250-350 N) at every 5 deg (0-30 deg), 42 a engine, none of them trained. Where
# untrained.yaml samples 6 such pushes, this one tells a store whose landings hold only
# near their own push from one that carries over (README, "Pushes that were never
# trained").
#   fallbench run scenarios/untrained_dense.yaml
name: untrained_dense
description: Learned tripod on 42 pushes between the training pushes (every 20 N, every 5 deg), on every engine
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers: [none, tripod]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [250, 270, 290, 310, 330, 350]
  angles_deg: [0, 5, 10, 15, 20, 25, 30]
