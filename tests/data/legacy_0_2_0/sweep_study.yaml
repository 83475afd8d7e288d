# A sweep as 0.2.0 wrote it: a dotted path into the `resolution` block.
name: sweep_legacy
defaults: {terrain: flat, duration_s: 0.4}
sweep:
  design: grid
  parameters:
    resolution.tire_hint_m: [0.1, 0.2]
