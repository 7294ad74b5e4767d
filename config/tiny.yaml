# Tiny preset for tests and quick trials: a small three-bladed rotor at a coarse
# resolution (n = 6, delta psi = 30 deg, cells of R/8 -> a 32 x 32 image), so
# a second of real time costs a few milliseconds.  Not a real rotor.
/**/rotor_node:            # any namespace (ros2 run ... -r __ns:=/main_rotor)
  ros__parameters:
    radius: 1.0              # m
    blades: 3                # b > 2: the multiblade tip-path plane is the plain transform
    chord: 0.08              # m
    twist_deg: -8.0
    root_cutout: 0.15
    omega: 40.0              # rad/s -> dt = 13.09 ms, 76.4 steps/s
    lift_slope: 5.73
    cd0: 0.008
    air_density: 1.225
    rotation: ccw
    hinge_offset: 0.05
    flap_spring: 0.0
    precone_deg: 0.0
    lock_number: 6.0
    flapping: true
    segments: 6
    azimuth_step_deg: 30.0
    cells_per_radius: 8
    field_extent: 2.0
    tip_upwash_extent: 0.5
    attenuation: variable
    tip_upwash: true
    v0_mode: disk_mean
    inflow_model: lmt
    initial_collective_deg: 8.0
