# Fig. 13 preset: rapid increase of collective pitch in hover (mu = 0, b = 4,
# theta_t = -8.3 deg, blades free to flap), Azuma & Kawachi (1979).
# Source: the paper gives b = 4, twist -8.3 deg and v0 by the instantaneous
# disk mean (its solid line); it does not give the rotor, the pitch values or
# the step time.  Assumed: the H-34 class rotor of config/default.yaml
# (R = 8.53 m, c = 0.417 m, 221 rpm, sigma = 0.062, hinge offset 0.036 R,
# Lock number 8, NACA 0012 a = 5.73, root cutout 0.15 R), n = 20,
# delta psi = 5 deg, cells of R/80; lmt-validate steps the collective from 6
# to 8 deg (at 0.75 R) in one increment.  Variable attenuation C; no tip-side
# upwash (in hover no blade reads it).
/**/rotor_node:
  ros__parameters:
    radius: 8.53             # m
    blades: 4
    chord: 0.417             # m
    twist_deg: -8.3
    twist_law: linear
    root_cutout: 0.15
    omega: 23.14             # rad/s (221 rpm)
    lift_slope: 5.73
    cd0: 0.008
    air_density: 1.225
    rotation: ccw
    hinge_offset: 0.036
    flap_spring: 0.0
    precone_deg: 0.0
    lock_number: 8.0
    flapping: true
    segments: 20
    azimuth_step_deg: 5.0
    cells_per_radius: 80
    field_extent: 2.0
    tip_upwash_extent: 0.25
    attenuation: variable
    tip_upwash: false
    v0_mode: disk_mean
    inflow_model: lmt
