# A tiny study that runs today: two short baseline runs on flat ground.
# For the tests and for trying the runner:
#   sprayer-drake study studies/smoke.yaml --out results/smoke
name: smoke
description: >-
  Two 0.4 s baseline runs on flat ground, the second with a stiffer
  compression damper. Checks the study runner, metrics.csv and the report;
  the numbers mean little (the machine is still settling).
defaults:
  suspension: baseline
  terrain: flat
  duration_s: 0.4
runs:
  - id: flat_default
  - id: flat_stiff_damper
    scenario:
      air_spring: {damping_compression_N_s_m: 16000.0}
