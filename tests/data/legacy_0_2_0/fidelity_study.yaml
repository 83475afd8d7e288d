# A study as 0.2.0 wrote it: `resolution` in its defaults and a run's.
name: legacy_fidelity
defaults:
  terrain: flat
  duration_s: 0.4
  resolution: {tire_hint_m: 0.05}
runs:
  - id: baseline_fine
  - id: optimized_fine
    scenario:
      suspension: optimized
      resolution: {optimization_tire_hint_m: 0.01}
