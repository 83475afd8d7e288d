# A boom strike and a breakaway: the right boom's outer section meets the
# 2.0 m bank of terrain boom_strike_bank (docs/terrain.md) at 3 m/s, about
# 3.1 s in; it breaks away, swings back 11.6 deg and is on its stop again
# 0.21 s after the peak. With --replay the red spheres mark the 13 boom
# contact points.
#   sprayer-drake simulate --scenario scenarios/boom_strike.yaml --replay --out results/boom_strike
suspension: baseline
terrain: boom_strike_bank
speed_m_s: 3.0
duration_s: 5.0
boom_ground_contact: true
drive:
  start_s: 0.2
sensors:
  initialisation_s: 0.2
metrics_start_s: 0.5
