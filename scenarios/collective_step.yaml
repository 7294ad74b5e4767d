# Collective step in hover (the paper's transient case, Figs. 13-14).
# The rotor starts from still air at 5 deg collective, its wake builds up for
# 0.8 s (about three revolutions of the default H-34 rotor), then the
# collective steps to 9 deg and the thrust overshoots while the inflow catches
# up.  Lockstep: one pitch_cmd per model step (delta psi / omega), so the run
# is the same on every machine.
name: collective step in hover
description: hover at 5 deg, collective step to 9 deg at t = 0.8 s
clock_mode: lockstep
duration: 2.0            # s of model time
initial:
  collective_deg: 5.0
  cyclic_cos_deg: 0.0
  cyclic_sin_deg: 0.0
timeline:
  - t: 0.8
    step: {collective_deg: 9.0}
