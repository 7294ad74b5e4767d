# Fig. 9 preset: the paper's hovering two-bladed untwisted rotor (mu = 0, b = 2,
# theta_t = 0 deg), Azuma & Kawachi (1979), "Hovering Rotor" section.
# Source: the paper gives b = 2, untwisted, n = 20 and delta psi = 2 pi / b;
# the model rotor of its Ref. 10 (geometry, test data) is not in the text.
# Assumed: solidity 0.05 (chord = 0.05 pi R / 2), a = 5.73 (NACA 0012),
# root cutout 0.15 R, R = 1 m and Omega = 100 rad/s (results are
# nondimensional: C_T, lambda and dC_T/dx do not depend on R or Omega),
# flapping locked (steady hover: coning only tilts the lift by cos beta0 >
# 0.998; locked keeps the case identical to the BEMT reference), field cells
# of R/40 (the axisymmetric steady state does not depend on the cell size).
/**/rotor_node:
  ros__parameters:
    radius: 1.0              # m
    blades: 2
    chord: 0.07854           # m, sigma = 0.05
    twist_deg: 0.0
    twist_law: linear
    root_cutout: 0.15        # r/R
    omega: 100.0             # rad/s
    lift_slope: 5.73         # 1/rad
    cd0: 0.008
    air_density: 1.225       # kg/m^3
    rotation: ccw
    hinge_offset: 0.0
    flap_spring: 0.0
    precone_deg: 0.0
    lock_number: 8.0
    flapping: false
    segments: 20
    azimuth_step_deg: 180.0  # 2 pi / b, as in the paper
    cells_per_radius: 40
    field_extent: 2.0
    tip_upwash_extent: 0.25
    attenuation: variable
    tip_upwash: false
    v0_mode: disk_mean
    inflow_model: lmt
