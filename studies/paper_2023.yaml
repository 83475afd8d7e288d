# The paper's virtual test matrix (Adams, Darr & Shah, J. ASABE 66(1) 2023,
# Table 2) with its published results (Table 3 and the text), for the report:
# the demo (`make demo`). The designed aggressive field and the runs with
# the booms on the ground are in studies/paper_2023_extended.yaml.
#   sprayer-drake study studies/paper_2023.yaml --out results/paper_2023
name: paper_2023
description: >-
  Adams, Darr & Shah (2023), Table 2: baseline (air springs and hard stops)
  and optimized (optimization subsystem with the 1614 mm prismatic
  constraint, free-floating cylinder, air springs and hard stops off)
  suspension, on the single ramp at 4.47 m/s and on the aggressive field
  identified from the paper's baseline at 5.36 m/s, on the machine the
  single ramp identified (air spring gas volume 10.87 L); boom height
  control on,
  target 1270 mm; 5 s stationary initialisation, metrics from t = 5 s. The
  booms pass through the ground as they most likely did in the paper's
  model.
defaults:
  metrics_start_s: 5.0
  boom_control: true
  boom_target_height_m: 1.27
  boom_ground_contact: false
  # the machine as the single ramp identified it (the air spring's gas
  # volume, studies/calibrate_machine_ramp.yaml: the paper's "compresses by
  # about 50 mm"); the optimized configuration has no air spring force
  air_spring: {gas_volume_nominal_m3: 0.01087068001104627}
# The prediction's spread over the terrains the identification leaves open:
# studies/paper_2023_ensemble.yaml's 20 members (40 runs, 85 min on two
# cores beside another study), shown in the report from its measured
# ensemble.csv, not rerun
ensemble_summary:
  file: paper_2023_ensemble.csv
  study: paper_2023_ensemble.yaml
# What the paper's signs rest on: studies/paper_2023_signs.yaml's factorial
# (the leg's stiffness, wheel and the cylinder's damper over six fields,
# screened on the fast tier, the quoted cells confirmed on the reference),
# shown from its measured signs.csv, not rerun
signs_summary:
  file: paper_2023_signs.csv
  study: paper_2023_signs.yaml
runs:
  - id: baseline_single_ramp
    description: Table 2, test 1
    scenario: {suspension: baseline, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25}
  # At 1 ms, the step its convergence study asks for: at the 2 ms
  # default the chassis rocking on its tire-like legs is damped by the step
  # too, and the comfort RMS comes out 2.7 % low (docs/optimization.md,
  # "Numerics (0.4.0)"). Every other run is at the defaults.
  - id: optimized_single_ramp
    description: Table 2, test 3
    scenario: {suspension: optimized, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25, plant: {time_step: 0.001}}
  # Tests 2 and 4 on the field identified from the paper's baseline with
  # that machine frozen (studies/calibrate_aggressive_terrain.yaml,
  # docs/terrain.md), the optimized run a prediction; its spread over the
  # terrains the paper leaves open is studies/paper_2023_ensemble.yaml. The
  # designed field of the paper's figure 7 is in
  # studies/paper_2023_extended.yaml.
  - id: baseline_aggressive_identified
    description: Table 2, test 2, on the identified field
    scenario: {suspension: baseline, terrain: aggressive_identified,
               speed_m_s: 5.36, duration_s: 35}
  - id: optimized_aggressive_identified
    description: Table 2, test 4, on the identified field (a prediction)
    scenario: {suspension: optimized,
               terrain: aggressive_identified,
               speed_m_s: 5.36, duration_s: 35}
comparisons:
  - {baseline: baseline_single_ramp, variant: optimized_single_ramp}
  - {baseline: baseline_aggressive_identified,
     variant: optimized_aggressive_identified}
paper:
  # Table 3 (aggressive terrain only; the paper gives no single-ramp values).
  baseline_aggressive_identified:
    max_tire_load_N: 81029
    rms_accel_comfort_m_s2: 1.50
    boom_height_std_mm: 970.47
  optimized_aggressive_identified:
    max_tire_load_N: 95476
    rms_accel_comfort_m_s2: 2.19
    boom_height_std_mm: 781.46
    # Text on figure 12: within +/-101.6 mm 81.0 % and within +/-152.4 mm
    # 95.4 % of the time.
    stroke_in_range_pct_101_6: 81.0
    stroke_in_range_pct_152_4: 95.4
