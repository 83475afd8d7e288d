# The trade-off the paper found between operator comfort and boom stability
# (issue 10), mapped instead of read at one point: the trajectory
# optimisation's cost weight on the seat's acceleration (x, y, z)
# (trajopt.cab_acceleration_weight; 0 = the paper's terrain following only)
# swept over decades, each plan replayed in the full model with boom control
# on, beside the paper's two points (baseline and optimized suspension).
# The report plots ISO 2631-1 comfort against boom height SD with the
# Pareto front.
#   sprayer-drake study studies/comfort_vs_boom.yaml --out results/comfort_vs_boom
#   (add --executor dask --workers N, or --scheduler tcp://HOST:PORT)
name: comfort_vs_boom
description: >-
  Operator comfort (ISO 2631-1 a_v and the paper's equation 1 at the seat)
  against boom height SD at the right outer sensor on the aggressive
  terrain at 5.36 m/s: the baseline and the paper's optimized suspension,
  and replays of ideal cylinder forces planned with an increasing weight
  on the seat's acceleration (all three axes). Boom control on, 5 s stationary
  start, metrics from 5 s.
defaults:
  terrain: aggressive
  speed_m_s: 5.36
  duration_s: 35
  boom_control: true
  metrics_start_s: 5.0
runs:
  - id: baseline_aggressive
    description: The paper's baseline (air springs, dampers, hard stops).
    scenario: {suspension: baseline}
  - id: optimized_aggressive
    description: The paper's optimization subsystem (prismatic method).
    scenario: {suspension: optimized}
sweep:
  id: replay_cabw
  description: >-
    Replays of the cylinder-force plan for each cab-acceleration weight
    (1 m/s^2 of seat acceleration, any axis, costs the weight; a corner
    height error of 1 mm costs 1).
  design: list
  scenario: {suspension: trajopt_replay}
  parameters:
    trajopt.cab_acceleration_weight: [0, 1, 10, 100, 1000, 10000, 100000]
comparisons:
  - {baseline: baseline_aggressive, variant: optimized_aggressive}
paper:
  # Table 3 (as in studies/paper_2023.yaml)
  baseline_aggressive: {max_tire_load_N: 81029, rms_accel_comfort_m_s2: 1.50,
                        boom_height_std_mm: 970.47}
  optimized_aggressive: {max_tire_load_N: 95476, rms_accel_comfort_m_s2: 2.19,
                         boom_height_std_mm: 781.46}
