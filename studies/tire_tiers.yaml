# The fast tire tier against the hydroelastic reference (issue 32, item 3):
# the paper study's four Table 2 runs and the designed aggressive field,
# baseline and optimized, each once on the hydroelastic tire (the reference,
# the `*__hydroelastic` runs) and once with every tire on the radial-spring
# ride tire (`*__radial_spring`: the regular tires and, in the optimized
# configuration, the optimization tires too; the optimization leg also
# damped and small, issue 42). The report pairs each fast run
# with its reference (Comparisons: every headline metric side by side) and
# validates the FR stroke, the chassis roll and the right outer boom height
# against the reference run's (Sprague-Geers, Russell, Pearson).
#   sprayer-drake study studies/tire_tiers.yaml --out results/tire_tiers \
#       --workers 2
# About 25 minutes on two workers (docs/performance.md, "A fast tire tier").
name: tire_tiers
description: >-
  The radial-spring ride tire against the hydroelastic reference on the
  paper's Table 2 runs (single ramp at 4.47 m/s, the identified aggressive
  field at 5.36 m/s) and on the designed aggressive field, baseline and
  optimized suspension, on the machine the single ramp identified; boom
  height control on at 1270 mm, the booms through the ground; 5 s
  stationary initialisation, metrics from t = 5 s.
defaults:
  metrics_start_s: 5.0
  boom_control: true
  boom_target_height_m: 1.27
  boom_ground_contact: false
  air_spring: {gas_volume_nominal_m3: 0.01087068001104627}
runs:
  - id: baseline_single_ramp__hydroelastic
    description: Table 2, test 1, hydroelastic tires
    scenario: {suspension: baseline, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25, tire: {model: hydroelastic}}
  - id: baseline_single_ramp__radial_spring
    description: Table 2, test 1, radial-spring tires
    scenario: {suspension: baseline, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25, tire: {model: radial_spring}}
  - id: optimized_single_ramp__hydroelastic
    description: Table 2, test 3 (1 ms, as the paper study), hydroelastic tires
    scenario: {suspension: optimized, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25, plant: {time_step: 0.001}, tire: {model:
               hydroelastic}, optimization: {tire: {model: hydroelastic}}}
  - id: optimized_single_ramp__radial_spring
    description: Table 2, test 3 (1 ms, as the paper study), radial-spring tires
    scenario: {suspension: optimized, terrain: single_ramp, speed_m_s: 4.47,
               duration_s: 25, plant: {time_step: 0.001}, tire: {model:
               radial_spring}, optimization: {tire: {model: radial_spring}}}
  - id: baseline_aggressive_identified__hydroelastic
    description: Table 2, test 2, on the identified field, hydroelastic tires
    scenario: {suspension: baseline, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: hydroelastic}}
  - id: baseline_aggressive_identified__radial_spring
    description: Table 2, test 2, on the identified field, radial-spring tires
    scenario: {suspension: baseline, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: radial_spring}}
  - id: optimized_aggressive_identified__hydroelastic
    description: Table 2, test 4, on the identified field, hydroelastic tires
    scenario: {suspension: optimized, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: hydroelastic}, optimization:
               {tire: {model: hydroelastic}}}
  - id: optimized_aggressive_identified__radial_spring
    description: Table 2, test 4, on the identified field, radial-spring tires
    scenario: {suspension: optimized, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: radial_spring}, optimization:
               {tire: {model: radial_spring}}}
  - id: baseline_aggressive__hydroelastic
    description: the designed aggressive field, baseline, hydroelastic tires
    scenario: {suspension: baseline, terrain: aggressive, speed_m_s: 5.36,
               duration_s: 35, tire: {model: hydroelastic}}
  - id: baseline_aggressive__radial_spring
    description: the designed aggressive field, baseline, radial-spring tires
    scenario: {suspension: baseline, terrain: aggressive, speed_m_s: 5.36,
               duration_s: 35, tire: {model: radial_spring}}
  - id: optimized_aggressive__hydroelastic
    description: the designed aggressive field, optimized, hydroelastic tires
    scenario: {suspension: optimized, terrain: aggressive, speed_m_s: 5.36,
               duration_s: 35, tire: {model: hydroelastic}, optimization: {tire:
               {model: hydroelastic}}}
  - id: optimized_aggressive__radial_spring
    description: the designed aggressive field, optimized, radial-spring tires
    scenario: {suspension: optimized, terrain: aggressive, speed_m_s: 5.36,
               duration_s: 35, tire: {model: radial_spring}, optimization: {tire:
               {model: radial_spring}}}
  # the optimization leg beside the default (undamped, half-diameter):
  # issue 31's damped cylinder and the small 0.2 m wheel (damped: without
  # the damper the reference rolls over on it, docs/optimization.md, "The
  # three open choices"), on the identified field
  - id: optimized_aggressive_identified_damped__hydroelastic
    description: Table 2, test 4, on the identified field, the damped leg, hydroelastic tires
    scenario: {suspension: optimized, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: hydroelastic}, optimization:
               {cylinder_damper: true, tire: {model: hydroelastic}}}
  - id: optimized_aggressive_identified_damped__radial_spring
    description: Table 2, test 4, on the identified field, the damped leg, radial-spring tires
    scenario: {suspension: optimized, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: radial_spring}, optimization:
               {cylinder_damper: true, tire: {model: radial_spring}}}
  - id: optimized_aggressive_identified_small_wheel__hydroelastic
    description: Table 2, test 4, on the identified field, the small wheel leg, hydroelastic tires
    scenario: {suspension: optimized, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: hydroelastic}, optimization:
               {cylinder_damper: true, leg_radius_m: 0.2, tire: {model: hydroelastic}}}
  - id: optimized_aggressive_identified_small_wheel__radial_spring
    description: Table 2, test 4, on the identified field, the small wheel leg, radial-spring tires
    scenario: {suspension: optimized, terrain: aggressive_identified, speed_m_s:
               5.36, duration_s: 35, tire: {model: radial_spring}, optimization:
               {cylinder_damper: true, leg_radius_m: 0.2, tire: {model: radial_spring}}}
# each fast run against its reference run
comparisons:
  - {baseline: baseline_single_ramp__hydroelastic, variant: baseline_single_ramp__radial_spring}
  - {baseline: optimized_single_ramp__hydroelastic, variant: optimized_single_ramp__radial_spring}
  - {baseline: baseline_aggressive_identified__hydroelastic, variant: baseline_aggressive_identified__radial_spring}
  - {baseline: optimized_aggressive_identified__hydroelastic, variant: optimized_aggressive_identified__radial_spring}
  - {baseline: baseline_aggressive__hydroelastic, variant: baseline_aggressive__radial_spring}
  - {baseline: optimized_aggressive__hydroelastic, variant: optimized_aggressive__radial_spring}
  - {baseline: optimized_aggressive_identified_damped__hydroelastic, variant: optimized_aggressive_identified_damped__radial_spring}
  - {baseline: optimized_aggressive_identified_small_wheel__hydroelastic, variant: optimized_aggressive_identified_small_wheel__radial_spring}
validation:
  - {run: baseline_single_ramp__radial_spring, reference_run: baseline_single_ramp__hydroelastic,
     channels: [stroke_FR_mm, chassis_roll_deg, boom_height_R_outer_mm]}
  - {run: optimized_single_ramp__radial_spring, reference_run: optimized_single_ramp__hydroelastic,
     channels: [stroke_FR_mm, chassis_roll_deg, boom_height_R_outer_mm]}
  - {run: baseline_aggressive_identified__radial_spring, reference_run: baseline_aggressive_identified__hydroelastic,
     channels: [stroke_FR_mm, chassis_roll_deg, boom_height_R_outer_mm]}
  - {run: optimized_aggressive_identified__radial_spring, reference_run: optimized_aggressive_identified__hydroelastic,
     channels: [stroke_FR_mm, chassis_roll_deg, boom_height_R_outer_mm]}
  - {run: baseline_aggressive__radial_spring, reference_run: baseline_aggressive__hydroelastic,
     channels: [stroke_FR_mm, chassis_roll_deg, boom_height_R_outer_mm]}
  - {run: optimized_aggressive__radial_spring, reference_run: optimized_aggressive__hydroelastic,
     channels: [stroke_FR_mm, chassis_roll_deg, boom_height_R_outer_mm]}
