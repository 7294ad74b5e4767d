# Figs. 10-12 and 15 preset: the advancing H-34 class rotor (mu = 0.18, b = 4,
# theta_t = -8.3 deg), Azuma & Kawachi (1979), with the paper's forward-flight
# choices: constant attenuation C (Eq. 17 at x = 3/4, psi = 90 deg), tip-side
# upwash (Eq. 14), n = 20, delta psi = 5 deg, cells of R/80 (the paper's
# 160 x 320 mesh of R/80 squares; ours is a 320 x 320 square of half width 2 R).
# Source: the rotor values are config/default.yaml's (NASA H-34 full-scale
# data: R = 28 ft, c = 16.4 in, b = 4, 221 rpm, sigma = 0.062, hinge offset
# 1 ft, Lock number ~ 8).  Assumed: NACA 0012 (a = 5.73, cd0 = 0.008), root
# cutout 0.15 R, sea-level air; the flight condition (collective 8 deg at
# 0.75 R, shaft level, V = 0.18 Omega R) is set by lmt-validate, not here --
# the paper's trim (shaft tilt, cyclic) of the flight test is not in the text.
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
    attenuation: constant
    tip_upwash: true
    v0_mode: disk_mean
    inflow_model: lmt
