# A scenario as 0.2.0 wrote it: the tires' mesh resolution in the
# `resolution` block (0.3.0 moved it into the tire templates' blocks).
suspension: optimized
terrain: single_ramp
duration_s: 25
speed_m_s: 4.47
resolution:
  tire_hint_m: 0.05
  optimization_tire_hint_m: 0.01
