# One push, 280 N at 0 deg for 0.1 s: the paper's example case (Figs. 4-10).
name: single_push
description: 280 N, 0 deg, 0.1 s push; force, energy and PE-KE plots
robot: fullsize
simulators: [mujoco]
controllers: [none, limp, knee, tripod]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [280]
  angles_deg: [0]
report: {compare_with_paper: true}   # the paper's numbers for this push beside ours
