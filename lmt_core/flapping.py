"""Blade flapping, Eq. (13), with the hub-rate terms the paper leaves out.

Each blade k has its own flap angle beta_k about a hinge at r_beta = x_beta R
with a spring k_beta about the precone beta_p.  In the hub frame of REP-103
(x forward, y left, z up; rotor counter-clockwise from above, psi = 0 aft)
with hub rates (p, q) the equation of motion is

    I_b beta'' + M_b Om^2 beta + k_b (beta - beta_p)
        = M_aero + M_b [2 Om (p cos psi + q sin psi) - q' cos psi + p' sin psi]

with M_aero = R^2 sum_i l_i (x_i - x_beta) dx_i (Eq. 13) and Om the blade's
rotation rate in the air (Omega + r).  The bracket is the gyroscopic and
hub-angular-acceleration moment (derived for these axes; the paper's
2 Om M_b (p cos psi - q sin psi) + M_b (p' sin psi + q' cos psi) in its own
axes).

Integration: Newmark's average-acceleration (trapezoidal) rule, unconditionally
stable, with the stiffness (centrifugal + spring) and the quasi-steady
aerodynamic damping D implicit; the rest of the aerodynamic moment is held
over the step.  Stable at any azimuth step, including the paper's
delta psi = 2 pi / b in hover.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True)
def newmark_step(beta, beta_dot, beta_ddot, force, inertia, damping, stiffness, dt):
    """Advance I b'' + D b' + K b = F (F held) by dt; returns (b, b', b'')."""
    predictor_b = beta + dt * beta_dot + 0.25 * dt * dt * beta_ddot
    predictor_bd = beta_dot + 0.5 * dt * beta_ddot
    acc = (force - damping * predictor_bd - stiffness * predictor_b) / (
        inertia + 0.5 * dt * damping + 0.25 * dt * dt * stiffness)
    return predictor_b + 0.25 * dt * dt * acc, predictor_bd + 0.5 * dt * acc, acc
