# Identify the paper's aggressive terrain with the machine frozen (issue 31,
# item 3): the machine is the one the single ramp identified
# (studies/calibrate_machine_ramp.yaml: the air spring's gas volume, 10.87
# L; every other machine parameter as docs/parameters.md documents it), and
# only the two terraces are free: four parameters against five independent
# residuals, the integer episode count a constraint, not a residual.
# The paper's optimized numbers (Table 3's changes) are in no objective.
# Every evaluation is screened on the radial-spring tire (about 11x
# faster on this run, its metrics within 2 % of the hydroelastic tire's
# except the peak load, +6 %: docs/performance.md), and the best five are
# run again on the hydroelastic reference: 313 runs in 31 min on two
# workers (docs/terrain.md).
#   sprayer-drake calibrate studies/calibrate_aggressive_terrain.yaml \
#       --out results/calibrate_aggressive_terrain --workers 2
name: calibrate_aggressive_terrain
description: >-
  The paper's baseline aggressive run (Table 2, test 2: baseline
  suspension, 5.36 m/s, boom height control on at 1270 mm) against its
  published baseline values (maximum tire load 81,029 N, RMS acceleration
  comfort 1.50 m/s², boom height SD 970.47 mm) and its words on figure 12
  (the FR extension stop reached in two episodes, "a plateau twice", near
  17 s and 28 s), on the ramp-identified machine. Free: the terraces'
  crest heights and skews. The rolling field stays as the first
  identification left it (long wave 0.170 m, no medium wave).
scenario:
  suspension: baseline
  terrain: aggressive
  speed_m_s: 5.36
  duration_s: 35
  boom_control: true
  boom_target_height_m: 1.27
  boom_ground_contact: false
  metrics_start_s: 5.0
  # the machine, frozen: identified on the ramp (issue 31, item 2)
  air_spring: {gas_volume_nominal_m3: 0.01087068001104627}
  aggressive_terrain:
    long_wave: {amplitude_m: 0.16957952121641}
    medium_wave: {amplitude_m: 0.0}
parameters:
  # how high each terrace stands, and how skewed it lies across the track
  # (the left-right difference a skewed ridge puts under the machine is
  # what rolls it and swings the boom tips; docs/terrain.md)
  aggressive_terrain.first_terrace.crest_height_m:
    {min: 0.3, max: 0.8, nominal: 0.5}
  aggressive_terrain.second_terrace.crest_height_m:
    {min: 0.3, max: 0.8, nominal: 0.5}
  aggressive_terrain.first_terrace.skew_deg: {min: 10, max: 45, nominal: 25}
  aggressive_terrain.second_terrace.skew_deg:
    {min: -45, max: -10, nominal: -20}
targets:
  metrics:
    max_tire_load_N: {value: 81029, tolerance: 4051}
    rms_accel_comfort_m_s2: {value: 1.50, tolerance: 0.075}
    boom_height_std_mm: {value: 970.47, tolerance: 48.5}
    extension_stop_episode_1_FR_s: {value: 17.0, tolerance: 0.75}
    extension_stop_episode_2_FR_s: {value: 28.0, tolerance: 0.75}
constraints:
  # "a plateau twice" (P:L75, figure 12): two episodes, not three
  extension_stop_episodes_FR: {min: 2, max: 2}
fidelity: {screen: radial_spring, confirm: 5}
regularisation: 0.1
# 300 screened trials of ~35 s (two at a time: ~90 min), the central
# differences at the best (8 more), then the best 5 on the reference
optimizer: {sampler: tpe, trials: 300, batch: 4, seed: 0, startup_trials: 30}
sensitivity: {step: 0.05, refine: 0}
max_run_wall_s: 900
