# Vertical climb from hover: the hub starts to rise along the shaft at up to
# 5 m/s (a climb ratio V_c / (Omega R) of 0.025 on the default rotor) while the
# collective is raised to hold the thrust, then a short collective doublet
# excites the climbing rotor.
name: climb from hover
description: hover at 7 deg, ramp to a 5 m/s climb with collective 7 -> 9 deg, then a doublet
clock_mode: lockstep
duration: 2.5
initial:
  collective_deg: 7.0
timeline:
  - t: 0.8
    ramp: {vz: 5.0, collective_deg: 9.0}
    duration: 0.5
  - t: 1.8
    doublet: {collective_deg: 0.5}
    width: 0.1
