# Identify on the single ramp, the one terrain the paper specifies fully,
# the machine parameters that have no published source and that its words
# on the baseline ramp run point at (Adams, Darr & Shah, J. ASABE 66(1)
# 2023, P:L64): the FR corner "first contacts the inclined portion of the
# ramp at about 11 seconds", "the suspension system compresses by about
# 50 mm", then extends, the chassis "rolling hard to the left", "until it
# eventually reaches the extension hard stop". Each parameter stays inside
# the range docs/parameters.md gives it; every sourced parameter stays as
# documented. Issue 31, item 2: the machine first, the terrain second.
#   sprayer-drake calibrate studies/calibrate_machine_ramp.yaml \
#       --out results/calibrate_machine_ramp --workers 2
name: calibrate_machine_ramp
description: >-
  The paper's baseline single-ramp run (Table 2, test 1: baseline
  suspension, 4.47 m/s, boom height control on at 1270 mm) against its
  words: the FR strut's first compression about 50 mm at about 11 s, then
  the FR extension stop reached. Free: the air spring's gas volume, the
  engineering estimate that sets how far a corner compresses when its
  wheel climbs.
scenario:
  suspension: baseline
  terrain: single_ramp
  speed_m_s: 4.47
  duration_s: 25
  boom_control: true
  boom_target_height_m: 1.27
  # as the paper study has it: the booms pass through the ground, as they
  # most likely did in the paper's model
  boom_ground_contact: false
  metrics_start_s: 5.0
parameters:
  # The gas volume sets the air spring's rate (about 1 / V0), and the rate
  # how far a corner compresses when its wheel climbs: a first search with
  # the strut damper free as well (compression 4000-32000, rebound
  # 8000-64000 N s/m) found the first compression 12 and 31 times less
  # sensitive to the dampers than to the gas volume over their ranges
  # (singular values of the residuals' Jacobian 6.48, 0.04, 0: one
  # combination identified, the gas volume's; docs/optimization.md, "The
  # machine on the ramp"), so the dampers stay as documented. Engineering
  # range, docs/parameters.md "Chassis suspension".
  air_spring.gas_volume_nominal_m3: {min: 0.010, max: 0.040, nominal: 0.020}
targets:
  metrics:
    # "compresses by about 50 mm": about, so +-10 mm
    stroke_first_compression_FR_mm: {value: -50.0, tolerance: 10.0}
    # (its "at about 11 seconds" is not a target: the terrain puts the
    # ramp's foot under the FR wheel at 11.0 s, and the compression peaks
    # 0.28-0.40 s later whatever the machine; the report shows it held)
    # "until it eventually reaches the extension hard stop": at least
    # once (here: one episode, half an episode's tolerance)
    extension_stop_episodes_FR: {value: 1, tolerance: 0.5}
regularisation: 0.1
# 10 trials of ~50 s each (two at a time on a 2-core machine, ~5 min),
# then one Levenberg-Marquardt step from the best (central differences)
optimizer: {sampler: tpe, trials: 10, batch: 2, seed: 0, startup_trials: 4}
sensitivity: {step: 0.05, refine: 1}
