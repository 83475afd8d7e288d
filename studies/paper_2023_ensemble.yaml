# Table 3 as an ensemble (issue 31, item 4): the paper's baseline and
# optimized aggressive runs on 20 terrains spread over the 95 % confidence
# region of studies/calibrate_aggressive_terrain.yaml (the terraces
# identified with the ramp-identified machine frozen; its
# ensemble_members.csv, copied to terrain/aggressive_identified_members.csv:
# each member feasible, the FR extension stop reached twice on the
# screening tire, and J within chi-square(4, 95 %) = 9.49 of the best), the
# prediction reported with the spread the unidentified terrain leaves. The
# best member first. Costly: two hydroelastic runs of 35 s per member
# (measured: the optimized about 190 s, the baseline about 80 s of wall
# time, two at a time on two cores: 20 members take about 45 min);
# `size` takes the first N.
#   sprayer-drake study studies/paper_2023_ensemble.yaml \
#       --out results/paper_2023_ensemble --workers 2
name: paper_2023_ensemble
description: >-
  Adams, Darr & Shah (2023), Table 2 tests 2 and 4 (baseline and optimized
  suspension, 5.36 m/s, boom height control on at 1270 mm) on each member
  of 20 aggressive terrains spread over the identification's confidence
  region, with the machine the single ramp identified (air spring gas
  volume 10.87 L). The booms pass through
  the ground, as they most likely did in the paper's model.
defaults:
  metrics_start_s: 5.0
  boom_control: true
  boom_target_height_m: 1.27
  boom_ground_contact: false
ensemble:
  id: ens
  members: ../terrain/aggressive_identified_members.csv
  size: 20
  baseline:
    suspension: baseline
    terrain: aggressive
    speed_m_s: 5.36
    duration_s: 35
    air_spring: {gas_volume_nominal_m3: 0.01087068001104627}
    aggressive_terrain:
      long_wave: {amplitude_m: 0.16957952121641}
      medium_wave: {amplitude_m: 0.0}
  variant: {suspension: optimized}
  paper:
    # Table 3, and the text on figure 12 (stroke coverage, optimized)
    baseline:
      max_tire_load_N: 81029
      rms_accel_comfort_m_s2: 1.50
      boom_height_std_mm: 970.47
    variant:
      max_tire_load_N: 95476
      rms_accel_comfort_m_s2: 2.19
      boom_height_std_mm: 781.46
      stroke_in_range_pct_101_6: 81.0
      stroke_in_range_pct_152_4: 95.4
