# Cyclic step from forward flight (the paper's Fig. 15 case, H-34 rotor).
# Advance ratio mu = V / (Omega R) = 0.18 with the default preset
# (Omega R = 23.14 rad/s * 8.53 m = 197.4 m/s, so V = 35.5 m/s), shaft tilted
# 5 deg forward: hub velocity through the air in the hub frame
# vx = V cos 5 deg = 35.4 m/s, vz = V sin 5 deg = 3.1 m/s.
# Collective and cyclic are near trim for that condition (forward cyclic,
# theta_1s < 0; small lateral theta_1c); the rotor settles for 1.5 s (about
# five revolutions), then the longitudinal cyclic steps by -1 deg.
# For another rotor scale vx and vz by its Omega R to keep mu = 0.18.
name: cyclic step from forward flight, mu = 0.18
description: steady forward flight at mu = 0.18, theta_1s step -4 -> -5 deg at t = 1.5 s
clock_mode: lockstep
duration: 3.0
initial:
  collective_deg: 8.5
  cyclic_cos_deg: 1.0
  cyclic_sin_deg: -4.0
  vx: 35.4               # m/s, hub frame, forward
  vz: 3.1                # m/s, along the shaft (air flows down through the disk)
timeline:
  - t: 1.5
    step: {cyclic_sin_deg: -5.0}
