# The Talos's forward landing on DART refined a third time for the pushes from 30 deg (the
# two that hit the head or the trunk): those pushes of
# scenarios/talos_refine_directional_forward_dart_peak.yaml, trial 0 from the DART store
# that scenario installs (robots/talos/stores/directional-talos-dart.json), the same cost,
# CMA-ES's initial step size halved (`sigma0: 0.5`), no neighbour check. With --merge it
# installs the refined entries in place of those pushes' entries and keeps the others
# (0 and 330 deg). Run after that scenario:
#   fallbench learn scenarios/talos_refine_directional_forward_dart_fine.yaml --merge
# (2026-12-24: 197 s on 2 cores, beside another run; in a DART-only copy of
# scenarios/talos_directions.yaml, 615.49 N from 30 deg now lands as intended, without its
# head hit (0.54x -> 0.73x `none`'s 10 ms peak), 738.59 N still hits it (3.7 kN instead of
# 8.1 kN); head hits 2 -> 1, 30 deg 0.45x -> 0.49x, DART's directional 0.408x -> 0.412x,
# every direction still at most 0.50x.)
name: talos_refine_directional_forward_dart_fine
description: on the PAL Talos (DART), the directional controller's forward landing refined a third time for 30 deg, with a smaller CMA-ES step
robot: talos
simulators: [dart]
controllers: [directional]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [492.39, 615.49, 738.59]
  angles_deg: [30]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  learner_params: {sigma0: 0.5}
  # A push stops when 10 trials bring under 1 % (after at least 12).
  trials: 40
  start: store             # trial 0: the DART directional store's values for the push
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true
