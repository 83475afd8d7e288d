# aggressive_identified: the aggressive field identified from the paper's
# baseline run (Adams, Darr & Shah, J. ASABE 66(1) 2023, Table 3 and the
# text on figure 12) by studies/calibrate_aggressive_paper.yaml: terrace
# crest heights and skews and the undulation amplitudes; every other field
# is the designed default (docs/terrain.md, "aggressive_identified").
# Identified together with hard_stop.stiffness_N_m = 1.677e6 N/m (the paper
# does not say what its stops are made of): studies/paper_2023.yaml runs
# the baseline on this field with it.
# The calibration's best, refine_1_step (objective 17.59 over 51 runs); its
# standard errors say the six targets do not pin all seven parameters down.
kind: aggressive
long_wave:
  amplitude_m: 0.16957952121641
  wavelength_x_m: 45.0
  wavelength_y_m: 0.0
  phase_rad: 0.3
medium_wave:
  amplitude_m: 2.6639902825181806e-05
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
  skew_deg: 32.98133399924676
  crest_height_m: 0.5117595178804341
  crest_length_m: 1.0
  front_slope_length_m: 4.0
  back_slope_length_m: 5.0
  channel_depth_m: 0.2
  channel_length_m: 1.0
  channel_slope_length_m: 2.5
second_terrace:
  crossing_s: 27.5
  skew_deg: -44.156701906479704
  crest_height_m: 0.4170613655589097
  crest_length_m: 1.0
  front_slope_length_m: 4.0
  back_slope_length_m: 5.0
  channel_depth_m: 0.2
  channel_length_m: 1.0
  channel_slope_length_m: 2.5
level_start_m: 8.0
fade_in_m: 12.0
placement_speed_m_s: 5.36
