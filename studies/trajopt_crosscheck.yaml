# The trajectory-optimisation cross-check of the paper's prismatic method
# (issue 7): on the single ramp and the aggressive terrain, (a) the paper's
# optimization subsystem, (b) the ideal cylinder forces from the QP on the
# reduced ride model (saved with each replay run as trajopt_plan.parquet),
# (c) their replay in the full model; and plans under the limits of a real
# active suspension, each replayed.
#   sprayer-drake study studies/trajopt_crosscheck.yaml --out results/trajopt_crosscheck
name: trajopt_crosscheck
description: >-
  Ideal cylinder forces two ways: the paper's prismatic-constraint
  optimization subsystem and a trajectory optimisation (Drake
  MathematicalProgram, Clarabel) of a seven-degree-of-freedom ride model
  whose parameters come from the same plant, replayed as active cylinders
  in the full hydroelastic model; with stroke, stroke-rate and force
  limits the paper's method cannot respect. Boom control on, 5 s
  stationary start, metrics from 5 s.
defaults:
  metrics_start_s: 5.0
  boom_control: true
runs:
  - id: baseline_single_ramp
    scenario: {suspension: baseline, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25}
  - id: prismatic_single_ramp
    scenario: {suspension: optimized, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25}
  - id: replay_single_ramp
    scenario: {suspension: trajopt_replay, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25}
  - id: replay_single_ramp_stroke_152_4
    scenario: {suspension: trajopt_replay, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               trajopt: {limits: {stroke_m: 0.1524}}}
  - id: replay_single_ramp_stroke_101_6
    scenario: {suspension: trajopt_replay, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               trajopt: {limits: {stroke_m: 0.1016}}}
  - id: replay_single_ramp_rate_0_25
    scenario: {suspension: trajopt_replay, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               trajopt: {limits: {stroke_rate_m_s: 0.25}}}
  - id: baseline_aggressive
    scenario: {suspension: baseline, terrain: aggressive, speed_m_s: 5.36, duration_s: 35}
  - id: prismatic_aggressive
    scenario: {suspension: optimized, terrain: aggressive, speed_m_s: 5.36, duration_s: 35}
  - id: replay_aggressive
    scenario: {suspension: trajopt_replay, terrain: aggressive, speed_m_s: 5.36, duration_s: 35}
  - id: replay_aggressive_stroke_101_6
    scenario: {suspension: trajopt_replay, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               trajopt: {limits: {stroke_m: 0.1016}}}
  - id: replay_aggressive_force_80kN
    scenario: {suspension: trajopt_replay, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               trajopt: {limits: {force_max_N: 80000, pushes_only: true}}}
comparisons:
  - {baseline: baseline_single_ramp, variant: prismatic_single_ramp}
  - {baseline: baseline_aggressive, variant: prismatic_aggressive}
crosscheck:
  - prismatic: prismatic_single_ramp
    replay: replay_single_ramp
    baseline: baseline_single_ramp
    limited: [replay_single_ramp_stroke_152_4, replay_single_ramp_stroke_101_6,
              replay_single_ramp_rate_0_25]
  - prismatic: prismatic_aggressive
    replay: replay_aggressive
    baseline: baseline_aggressive
    limited: [replay_aggressive_stroke_101_6, replay_aggressive_force_80kN]
