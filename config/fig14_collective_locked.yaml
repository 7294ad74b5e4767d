# Fig. 14 preset: rapid collective pitch with flapping locked, three-bladed
# untwisted rotor (mu = 0, b = 3, theta_t = 0 deg), Azuma & Kawachi (1979),
# compared there with momentum theory with apparent mass (8/3) rho R^3.
# Source: the paper gives b = 3, untwisted, flapping locked, n = 20 and
# delta psi = 10 deg (2.7 s/rev on the FACOM 230-75); not the rotor or the
# pitch values.  Assumed: three H-34 class blades (R = 8.53 m, c = 0.417 m,
# 221 rpm, so sigma = 0.0467), a = 5.73, root cutout 0.15 R, cells of R/80;
# lmt-validate steps the collective from 0 to 8 deg in one increment
# starting from still air.
/**/rotor_node:
  ros__parameters:
    radius: 8.53             # m
    blades: 3
    chord: 0.417             # m
    twist_deg: 0.0
    twist_law: linear
    root_cutout: 0.15
    omega: 23.14             # rad/s
    lift_slope: 5.73
    cd0: 0.008
    air_density: 1.225
    rotation: ccw
    hinge_offset: 0.036
    flap_spring: 0.0
    precone_deg: 0.0
    lock_number: 8.0
    flapping: false
    segments: 20
    azimuth_step_deg: 10.0
    cells_per_radius: 80
    field_extent: 2.0
    tip_upwash_extent: 0.25
    attenuation: variable
    tip_upwash: false
    v0_mode: disk_mean
    inflow_model: lmt
