# The paper's test matrix (Adams, Darr & Shah, J. ASABE 66(1) 2023, Table 2)
# in full: studies/paper_2023.yaml's four runs (the demo), the designed
# aggressive field after the paper's figure 7, and every aggressive run again
# with the booms on the ground. Run it after the demo into the same folder's
# cache and the demo's four runs are reused:
#   sprayer-drake study studies/paper_2023_extended.yaml --out results/paper_2023_extended
name: paper_2023_extended
description: >-
  Adams, Darr & Shah (2023), Table 2: baseline (air springs and hard stops)
  and optimized (optimization subsystem with the 1614 mm prismatic
  constraint, free-floating cylinder, air springs and hard stops off)
  suspension, on the single ramp at 4.47 m/s and on the aggressive terrain
  at 5.36 m/s; boom height control on, target 1270 mm; 5 s stationary
  initialisation, metrics from t = 5 s. The booms pass through the ground
  as they most likely did in the paper's model; the aggressive runs are
  repeated with boom ground contact on (the *_contact runs) to show what
  it changes in Table 3.
defaults:
  metrics_start_s: 5.0
  boom_control: true
  boom_target_height_m: 1.27
  boom_ground_contact: false
  # the machine as the single ramp identified it (studies/paper_2023.yaml)
  air_spring: {gas_volume_nominal_m3: 0.01087068001104627}
runs:
  - id: baseline_single_ramp
    description: Table 2, test 1
    scenario: {suspension: baseline, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25}
  - id: baseline_aggressive
    description: Table 2, test 2
    scenario: {suspension: baseline, terrain: aggressive, speed_m_s: 5.36,
               duration_s: 35}
  # At 1 ms, the step its convergence study asks for: at the 2 ms
  # default the chassis rocking on its tire-like legs is damped by the step
  # too, and the comfort RMS comes out 2.7 % low (docs/optimization.md,
  # "Numerics (0.4.0)"). Every other run is at the defaults.
  - id: optimized_single_ramp
    description: Table 2, test 3
    scenario: {suspension: optimized, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25, plant: {time_step: 0.001}}
  - id: optimized_aggressive
    description: Table 2, test 4
    scenario: {suspension: optimized, terrain: aggressive,
               speed_m_s: 5.36, duration_s: 35}
  # The same two runs on the field identified from the paper's baseline
  # with the machine frozen (studies/calibrate_aggressive_terrain.yaml,
  # docs/terrain.md), the optimized run a prediction.
  - id: baseline_aggressive_identified
    description: Table 2, test 2, on the identified field
    scenario: {suspension: baseline, terrain: aggressive_identified,
               speed_m_s: 5.36, duration_s: 35}
  - id: optimized_aggressive_identified
    description: Table 2, test 4, on the identified field (a prediction)
    scenario: {suspension: optimized,
               terrain: aggressive_identified,
               speed_m_s: 5.36, duration_s: 35}
  # The aggressive runs again with the booms on the ground (boom ground
  # contact on, breakaway outer sections): the report's "Boom ground
  # contact" section sets each beside its contact-off twin.
  - id: baseline_aggressive_contact
    description: Table 2, test 2, boom ground contact on
    scenario: {suspension: baseline, terrain: aggressive, speed_m_s: 5.36,
               duration_s: 35, boom_ground_contact: true}
  - id: optimized_aggressive_contact
    description: Table 2, test 4, boom ground contact on
    scenario: {suspension: optimized, terrain: aggressive,
               speed_m_s: 5.36, duration_s: 35, boom_ground_contact: true}
  - id: baseline_aggressive_identified_contact
    description: Table 2, test 2, on the identified field, boom ground
      contact on
    scenario: {suspension: baseline, terrain: aggressive_identified,
               speed_m_s: 5.36, duration_s: 35, boom_ground_contact: true}
  - id: optimized_aggressive_identified_contact
    description: Table 2, test 4, on the identified field (a prediction),
      boom ground contact on
    scenario: {suspension: optimized,
               terrain: aggressive_identified,
               speed_m_s: 5.36, duration_s: 35, boom_ground_contact: true}
comparisons:
  - {baseline: baseline_single_ramp, variant: optimized_single_ramp}
  - {baseline: baseline_aggressive, variant: optimized_aggressive}
  - {baseline: baseline_aggressive_identified,
     variant: optimized_aggressive_identified}
  - {baseline: baseline_aggressive_contact,
     variant: optimized_aggressive_contact}
  - {baseline: baseline_aggressive_identified_contact,
     variant: optimized_aggressive_identified_contact}
paper:
  # Table 3 (aggressive terrain only; the paper gives no single-ramp values).
  baseline_aggressive:
    max_tire_load_N: 81029
    rms_accel_comfort_m_s2: 1.50
    boom_height_std_mm: 970.47
  optimized_aggressive:
    max_tire_load_N: 95476
    rms_accel_comfort_m_s2: 2.19
    boom_height_std_mm: 781.46
    # Text on figure 12: within +/-101.6 mm 81.0 % and within +/-152.4 mm
    # 95.4 % of the time.
    stroke_in_range_pct_101_6: 81.0
    stroke_in_range_pct_152_4: 95.4
  # the same published values beside the identified field's runs
  baseline_aggressive_identified:
    max_tire_load_N: 81029
    rms_accel_comfort_m_s2: 1.50
    boom_height_std_mm: 970.47
  optimized_aggressive_identified:
    max_tire_load_N: 95476
    rms_accel_comfort_m_s2: 2.19
    boom_height_std_mm: 781.46
    stroke_in_range_pct_101_6: 81.0
    stroke_in_range_pct_152_4: 95.4
  # and beside the runs with boom ground contact on
  baseline_aggressive_contact:
    max_tire_load_N: 81029
    rms_accel_comfort_m_s2: 1.50
    boom_height_std_mm: 970.47
  optimized_aggressive_contact:
    max_tire_load_N: 95476
    rms_accel_comfort_m_s2: 2.19
    boom_height_std_mm: 781.46
  baseline_aggressive_identified_contact:
    max_tire_load_N: 81029
    rms_accel_comfort_m_s2: 1.50
    boom_height_std_mm: 970.47
  optimized_aggressive_identified_contact:
    max_tire_load_N: 95476
    rms_accel_comfort_m_s2: 2.19
    boom_height_std_mm: 781.46
