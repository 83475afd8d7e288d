# aggressive_identified: the aggressive field identified from the paper's
# baseline run (Adams, Darr & Shah, J. ASABE 66(1) 2023, Table 3 and the
# text on figure 12) with the machine frozen as the single ramp identified
# it (air spring gas volume 10.87 L: studies/calibrate_machine_ramp.yaml),
# by studies/calibrate_aggressive_terrain.yaml (0.4.0): the two terraces'
# crest heights and skews, four parameters against five residuals and the
# FR stop's two episodes as a constraint; the rolling field as the first
# identification (0.3.0) left it, long wave 0.170 m, no medium wave; every
# other field the designed default (docs/terrain.md, "aggressive_identified").
# The calibration's best, confirm_trial_0202 (objective 4.25 on the
# hydroelastic tire, 300 trials screened on the radial-spring tire, the
# best five confirmed). The terrain is not pinned down: the spread of the
# 95 % confidence region is terrain/aggressive_identified_members.csv.
kind: aggressive
long_wave:
  amplitude_m: 0.16957952121641
  wavelength_x_m: 45.0
  wavelength_y_m: 0.0
  phase_rad: 0.3
medium_wave:
  amplitude_m: 0.0
  wavelength_x_m: 17.0
  wavelength_y_m: 30.0
  phase_rad: 1.1
short_wave:
  amplitude_m: 0.06
  wavelength_x_m: 9.0
  wavelength_y_m: 12.0
  phase_rad: 2.0
first_terrace:
  crossing_s: 17.5
  skew_deg: 39.77096512631683
  crest_height_m: 0.4434855822633133
  crest_length_m: 1.0
  front_slope_length_m: 4.0
  back_slope_length_m: 5.0
  channel_depth_m: 0.2
  channel_length_m: 1.0
  channel_slope_length_m: 2.5
second_terrace:
  crossing_s: 27.5
  skew_deg: -43.818434735103764
  crest_height_m: 0.3686019785164433
  crest_length_m: 1.0
  front_slope_length_m: 4.0
  back_slope_length_m: 5.0
  channel_depth_m: 0.2
  channel_length_m: 1.0
  channel_slope_length_m: 2.5
level_start_m: 8.0
fade_in_m: 12.0
placement_speed_m_s: 5.36
