# Default preset: a Sikorsky H-34 (S-58) class main rotor, the rotor of
# Azuma & Kawachi's forward-flight case (Figs. 10-12 and 15), at the paper's
# resolution (n = 20, delta psi = 5 deg, field cells of R/80).
# Sources: NASA TN D-1637-era H-34 full-scale data (R = 28 ft, c = 16.4 in,
# b = 4, 221 rpm, sigma = 0.062, flap hinge offset 1 ft, Lock number ~ 8);
# twist -8.3 deg as in the paper.  Assumed: NACA 0012 sections (a = 5.73,
# cd0 = 0.008), root cutout 0.15 R, sea-level air.
/**/rotor_node:
  ros__parameters:
    radius: 8.53             # m
    blades: 4
    chord: 0.417             # m
    twist_deg: -8.3          # theta = theta0 + twist (x - 0.75)
    root_cutout: 0.15        # r/R
    omega: 23.14             # rad/s (221 rpm)
    lift_slope: 5.73         # 1/rad
    cd0: 0.008
    air_density: 1.225       # kg/m^3
    rotation: ccw
    hinge_offset: 0.036      # r_beta/R (0.305 m)
    flap_spring: 0.0         # N m/rad (articulated)
    precone_deg: 0.0
    lock_number: 8.0
    flapping: true
    segments: 20
    azimuth_step_deg: 5.0
    cells_per_radius: 80
    field_extent: 2.0        # half width of the field, in R
    tip_upwash_extent: 0.25  # R beyond the tip
    attenuation: variable
    tip_upwash: true
    v0_mode: disk_mean
    inflow_model: lmt
