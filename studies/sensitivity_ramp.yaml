# A variance-based sensitivity study (issue 10): how much of the spread of
# each headline metric on the paper's single ramp comes from the struts'
# rebound and compression damping and from the boom's wing-tilt gain.
# Sobol' design (SALib): 8 base samples x (3 parameters + 2) = 40 runs.
# The report gives first-order and total Sobol' indices with 95 %
# confidence intervals, per metric, as a table and a figure.
#   sprayer-drake study studies/sensitivity_ramp.yaml --out results/sensitivity_ramp
#   (add --executor dask --workers N, or --scheduler tcp://HOST:PORT)
# 8 base samples is a demonstration: the confidence intervals say how far
# to trust the indices; raise `samples` (a power of two) for a study.
name: sensitivity_ramp
description: >-
  Baseline suspension on the single ramp at 4.47 m/s (25 s, boom control
  on, metrics from 5 s): Sobol' sensitivity of the headline metrics to the
  air-spring strut's rebound and compression damping and to the boom's
  wing-tilt proportional gain.
defaults:
  suspension: baseline
  terrain: single_ramp
  speed_m_s: 4.47
  duration_s: 25
  boom_control: true
  metrics_start_s: 5.0
sweep:
  id: sens
  design: sobol
  samples: 8
  seed: 0
  parameters:
    air_spring.damping_rebound_N_s_m: {min: 8000, max: 32000}
    air_spring.damping_compression_N_s_m: {min: 4000, max: 16000}
    boom_controller.tilt.kp_1_s: {min: 0.75, max: 3.0, scale: log}
