# What an active suspension with real hydraulics keeps of the ideal
# (issue 18): the passive baseline, the four controllers of
# `suspension: active` on the default actuator (docs/active.md,
# docs/parameters.md), the paper's prismatic method, and the trajectory
# optimisation's cylinder forces replayed in the full model (the ideal,
# planned under the same +-101.6 mm stroke the struts have), on the single
# ramp and the aggressive terrain; the preview LQR once more with an ideal
# actuator; and a bandwidth x delay sweep of the preview LQR on the
# aggressive terrain. The report gives, per metric, the share of the
# ideal's improvement each run keeps, the cylinder sizing, and the map.
#   sprayer-drake study studies/active_suspension.yaml --out results/active_suspension
name: active_suspension
description: >-
  Active suspension (hydraulic cylinders beside the air springs: 5 Hz valve
  and pressure loop, 20 ms delay, 63/36 mm cylinders at 210 bar, 60 L/min
  valves, a 30 kW pump) under skyhook, groundhook, hybrid, LQR and preview
  LQR control, against the passive baseline and the trajectory
  optimisation's ideal forces replayed, on the single ramp at 4.47 m/s and
  the aggressive terrain at 5.36 m/s; boom control on, 5 s stationary
  start, metrics from 5 s.
defaults:
  metrics_start_s: 5.0
  boom_control: true
runs:
  - id: baseline_single_ramp
    scenario: {suspension: baseline, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25}
  - id: replay_single_ramp_stroke_101_6
    description: the ideal, planned within the struts' +-101.6 mm
    scenario: {suspension: trajopt_replay, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               trajopt: {limits: {stroke_m: 0.1016}}}
  - id: prismatic_single_ramp
    description: the paper's method (as in paper_2023)
    scenario: {suspension: optimized, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25}
  - id: skyhook_single_ramp
    scenario: {suspension: active, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               active: {control: {controller: skyhook}}}
  - id: groundhook_single_ramp
    scenario: {suspension: active, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               active: {control: {controller: groundhook}}}
  - id: hybrid_single_ramp
    scenario: {suspension: active, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               active: {control: {controller: hybrid}}}
  - id: lqr_single_ramp
    scenario: {suspension: active, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               active: {control: {controller: lqr}}}
  - id: preview_lqr_single_ramp
    scenario: {suspension: active, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               active: {control: {controller: preview_lqr}}}
  - id: preview_lqr_ideal_actuator_single_ramp
    description: >-
      200 Hz, no delay, 2 ms control period, no flow, pressure or power
      limit, a noiseless look-ahead sensor without latency
    scenario: {suspension: active, terrain: single_ramp, speed_m_s: 4.47, duration_s: 25,
               active: {actuator: {bandwidth_Hz: 200, delay_s: 0,
                                   control_period_s: 0.002,
                                   flow_max_m3_s: 1.0,
                                   pump_power_max_W: 1.0e9,
                                   supply_pressure_Pa: 1.0e9},
                        control: {controller: preview_lqr,
                                  preview_latency_s: 0,
                                  preview_noise_m: 0}}}
  - id: baseline_aggressive
    scenario: {suspension: baseline, terrain: aggressive, speed_m_s: 5.36, duration_s: 35}
  - id: replay_aggressive_stroke_101_6
    description: the ideal, planned within the struts' +-101.6 mm
    scenario: {suspension: trajopt_replay, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               trajopt: {limits: {stroke_m: 0.1016}}}
  - id: prismatic_aggressive
    description: the paper's method (as in paper_2023)
    scenario: {suspension: optimized, terrain: aggressive, speed_m_s: 5.36, duration_s: 35}
  - id: skyhook_aggressive
    scenario: {suspension: active, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               active: {control: {controller: skyhook}}}
  - id: groundhook_aggressive
    scenario: {suspension: active, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               active: {control: {controller: groundhook}}}
  - id: hybrid_aggressive
    scenario: {suspension: active, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               active: {control: {controller: hybrid}}}
  - id: lqr_aggressive
    scenario: {suspension: active, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               active: {control: {controller: lqr}}}
  - id: preview_lqr_aggressive
    scenario: {suspension: active, terrain: aggressive, speed_m_s: 5.36, duration_s: 35,
               active: {control: {controller: preview_lqr}}}
sweep:
  id: preview_lqr_bw_delay
  description: >-
    The preview LQR on the aggressive terrain over the actuator's
    bandwidth and delay (a diverged run is marked unstable).
  design: grid
  scenario: {suspension: active, terrain: aggressive, speed_m_s: 5.36,
             duration_s: 35, active: {control: {controller: preview_lqr}}}
  parameters:
    active.actuator.bandwidth_Hz: [2, 5, 20]
    active.actuator.delay_s: [0.0, 0.04, 0.1]
comparisons:
  - {baseline: baseline_single_ramp, variant: preview_lqr_single_ramp}
  - {baseline: baseline_aggressive, variant: preview_lqr_aggressive}
retained:
  - baseline: baseline_single_ramp
    ideal: replay_single_ramp_stroke_101_6
    runs: [skyhook_single_ramp, groundhook_single_ramp, hybrid_single_ramp,
           lqr_single_ramp, preview_lqr_single_ramp,
           preview_lqr_ideal_actuator_single_ramp, prismatic_single_ramp]
  - baseline: baseline_aggressive
    ideal: replay_aggressive_stroke_101_6
    runs: [skyhook_aggressive, groundhook_aggressive, hybrid_aggressive,
           lqr_aggressive, preview_lqr_aggressive, prismatic_aggressive]
