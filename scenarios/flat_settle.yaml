# The machine standing on flat ground: the static-equilibrium check and the
# demo until the paper study lands. Every field not given keeps its default
# (see sprayer_drake/scenario.py).
suspension: baseline
terrain: flat
duration_s: 5.0
plant:
  time_step: 0.002
  contact_model: hydroelastic
  discrete_contact_approximation: sap
log_period_s: 0.002
