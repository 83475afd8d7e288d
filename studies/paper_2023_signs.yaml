# What Table 3's signs rest on (issue 42): the three choices the paper
# leaves open in its optimization subsystem, crossed over six aggressive
# fields, screened on the fast tire tier and confirmed on the hydroelastic
# reference.
#
# - leg stiffness: the optimization tire's load at a deflection over the
#   regular tire's, 1 (the default: "a copy of the regular tires", P:L32),
#   3 and 10;
# - cylinder damper: the free-floating cylinder without (the default:
#   "free-float", P:L36) and with the strut's damper (issue 31's);
# - leg wheel: the half-diameter 0.4655 m (the default: "substantially
#   reduced" with "no major implications", P:L32-33) and a small 0.2 m
#   one ("the small, simplified optimization tire", P:L33);
# - terrains: the identified field, the designed field (figure 7's
#   reading), the designed field with both terraces square to the travel
#   (skew 0 / 0), and the ensemble members of the lowest, the median and
#   the highest baseline load (terrain/aggressive_identified_members.csv;
#   trial_0202, the best, is the identified field).
#
# 6 terrains x (12 cells + 1 baseline) screened; then, on the reference,
# each quoted cell on the identified, the designed and the square field
# (the defaults, the 0.4.0 leg, the small undamped wheel, and the screened
# cell nearest the paper's three changes): every one undamped, stiff or within 15 points of zero
# in a headline change is rerun, with its terrain's baseline.
#   sprayer-drake study paper_2023_signs --out results/paper_2023_signs \
#       --workers 2
name: paper_2023_signs
description: >-
  Adams, Darr & Shah (2023), Table 2 tests 2 and 4 (baseline and optimized
  suspension, 5.36 m/s, boom height control on at 1270 mm, the booms
  through the ground) on six aggressive fields, the optimization leg's
  stiffness, wheel size and the cylinder's damper crossed; screened on the
  radial-spring tire, the quoted cells confirmed on the hydroelastic
  reference; on the machine the single ramp identified (air spring gas
  volume 10.87 L).
defaults:
  metrics_start_s: 5.0
  boom_control: true
  boom_target_height_m: 1.27
  boom_ground_contact: false
  air_spring: {gas_volume_nominal_m3: 0.01087068001104627}
factorial:
  id: signs
  baseline: {suspension: baseline, speed_m_s: 5.36, duration_s: 35}
  variant: {suspension: optimized}
  members: ../terrain/aggressive_identified_members.csv
  terrains:
    identified: {terrain: aggressive_identified}
    designed: {terrain: aggressive}
    square:
      terrain: aggressive
      aggressive_terrain:
        first_terrace: {skew_deg: 0.0}
        second_terrace: {skew_deg: 0.0}
    low_load:
      terrain: aggressive
      member: trial_0283
      aggressive_terrain:
        long_wave: {amplitude_m: 0.16957952121641}
        medium_wave: {amplitude_m: 0.0}
    median_load:
      terrain: aggressive
      member: trial_0149
      aggressive_terrain:
        long_wave: {amplitude_m: 0.16957952121641}
        medium_wave: {amplitude_m: 0.0}
    high_load:
      terrain: aggressive
      member: trial_0043
      aggressive_terrain:
        long_wave: {amplitude_m: 0.16957952121641}
        medium_wave: {amplitude_m: 0.0}
  factors:
    k: {path: optimization.leg_stiffness_factor, levels: [1, 3, 10]}
    damper: {path: optimization.cylinder_damper, levels: [false, true]}
    r: {path: optimization.leg_radius_m, levels: [0.4655, 0.2]}
  screen:
    tire: {model: radial_spring}
  confirm:
    quoted:
      - {k: 1, damper: false, r: 0.4655}   # the defaults
      - {k: 1, damper: true, r: 0.4655}    # issue 31's damped leg
      - {k: 1, damper: false, r: 0.2}      # the small wheel, undamped
    terrains: [identified, designed, square]
    nearest_paper: true
    near_zero_points: 15
    # the fast tier overstates an undamped leg's comfort change by 8-17
    # points (issue 42): every undamped or stiff quoted cell is confirmed
    always: [{damper: false}, {k: 3}, {k: 10}]
  paper:
    baseline:
      max_tire_load_N: 81029
      rms_accel_comfort_m_s2: 1.50
      boom_height_std_mm: 970.47
    variant:
      max_tire_load_N: 95476
      rms_accel_comfort_m_s2: 2.19
      boom_height_std_mm: 781.46
