# Identify the paper's aggressive terrain from what the paper publishes of
# its baseline run (Adams, Darr & Shah, J. ASABE 66(1) 2023: Table 3, the
# text on figure 12): the aggressive family's terrace heights and skews and
# undulation amplitudes, and the one machine parameter the paper leaves
# without a source that the targets point at, the hard stops' stiffness.
# The optimized configuration's numbers are NOT targets: the optimized run
# on the identified field is a prediction.
#   sprayer-drake calibrate studies/calibrate_aggressive_paper.yaml \
#       --out results/calibrate_aggressive_paper --workers 2
name: calibrate_aggressive_paper
description: >-
  The paper's baseline aggressive run (Table 2, test 2: baseline suspension,
  5.36 m/s, boom height control on at 1270 mm) against its published
  baseline values: maximum tire load 81,029 N, RMS acceleration comfort
  1.50 m/s², boom height SD 970.47 mm at the right outer sensor, and the FR
  extension stop reached in two episodes near 17 s and 28 s. The terraces
  stay where the paper crosses them (17.5 s and 27.5 s).
scenario:
  suspension: baseline
  terrain: aggressive
  speed_m_s: 5.36
  duration_s: 35
  boom_control: true
  boom_target_height_m: 1.27
  metrics_start_s: 5.0
parameters:
  # the terraces: how high, and how skewed (the left-right difference a
  # skewed ridge puts across the track is what rolls the machine and
  # swings the boom tips); crests above ~0.9 m rolled the machine over
  aggressive_terrain.first_terrace.crest_height_m:
    {min: 0.3, max: 0.8, nominal: 0.5}
  aggressive_terrain.second_terrace.crest_height_m:
    {min: 0.3, max: 0.8, nominal: 0.5}
  aggressive_terrain.first_terrace.skew_deg: {min: 10, max: 45, nominal: 25}
  aggressive_terrain.second_terrace.skew_deg:
    {min: -45, max: -10, nominal: -20}
  # the rolling field
  aggressive_terrain.long_wave.amplitude_m: {min: 0.0, max: 0.4, nominal: 0.25}
  aggressive_terrain.medium_wave.amplitude_m:
    {min: 0.0, max: 0.2, nominal: 0.10}
  # the paper does not say what its stops are made of: an elastomer bump
  # stop (~1 MN/m) to steel on steel (docs/parameters.md, "Chassis
  # suspension")
  hard_stop.stiffness_N_m: {min: 1.0e6, max: 2.0e7, nominal: 1.0e7, scale: log}
targets:
  metrics:
    max_tire_load_N: {value: 81029, tolerance: 4051}
    rms_accel_comfort_m_s2: {value: 1.50, tolerance: 0.075}
    boom_height_std_mm: {value: 970.47, tolerance: 48.5}
    extension_stop_episodes_FR: {value: 2, tolerance: 0.5}
    extension_stop_episode_1_FR_s: {value: 17.0, tolerance: 0.75}
    extension_stop_episode_2_FR_s: {value: 28.0, tolerance: 0.75}
regularisation: 0.1
# 22 trials of ~100 s each (two at a time on a 2-core machine, ~40 min),
# then one Levenberg-Marquardt step from the best (central differences: 15
# runs, and 14 more for the sensitivities if the step improves)
optimizer: {sampler: tpe, trials: 22, batch: 2, seed: 0, startup_trials: 6}
sensitivity: {step: 0.05, refine: 1}
