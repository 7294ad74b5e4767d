"""Classical reference models for the validation report (``lmt-validate``).

Independent of the engine: nothing here imports ``lmt_core``'s aerodynamics
(numpy only), so a figure that puts an engine curve next to one of these
compares two separately written codes.  The engine does not use this module.

- :func:`lifting_line` -- Prandtl's lifting line by Glauert's Fourier series
  (the paper's Fig. 3 reference is Multhopp's solution of the same equation).
- :func:`bemt_hover` -- hover blade-element momentum theory, annulus by
  annulus, with or without Prandtl's tip-loss factor.
- :func:`momentum_inflow` -- Glauert's momentum theory, hover to forward flight.
- :func:`blade_element_thrust` -- C_T of a flap-locked blade in uniform inflow.
- :func:`apparent_mass_response` -- classical momentum theory with the
  apparent mass M0 = (8/3) rho R^3 of the disk (the paper's Fig. 14 reference):
  M0 dv/dt + 2 rho A v |v| = T_blade-element(theta(t), v).
- :func:`pitt_peters_time_constant` -- the one-state Pitt-Peters inflow time
  constant with blade-element feedback, linearised about a hover state.

Nondimensional throughout: lengths over R, speeds over Omega R, time as
azimuth psi = Omega t, C_T = T / (rho pi R^2 (Omega R)^2), lambda = v / (Omega R).
In hover the one-state Pitt-Peters equation *is* the momentum theory with
apparent mass: Pitt-Peters' M_11 = 8 / (3 pi) is (8/3) rho R^3 divided by
rho A R.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

__all__ = ["lifting_line", "LiftingLine", "bemt_hover", "momentum_inflow",
           "blade_element_thrust", "apparent_mass_response", "pitt_peters_time_constant",
           "APPARENT_MASS"]

#: Pitt-Peters / impervious-disk apparent mass, (8/3) rho R^3 over rho A R.
APPARENT_MASS = 8.0 / (3.0 * math.pi)


class LiftingLine:
    """Glauert's solution: ``cl`` (wing C_L), ``eta`` (|2y/b|, root to tip),
    ``lift`` (l per unit span, V = rho = 1), ``downwash`` (w / V), ``area``."""

    def __init__(self, cl, eta, lift, downwash, area):
        self.cl = cl
        self.eta = eta
        self.lift = lift
        self.downwash = downwash
        self.area = area


def lifting_line(chord: Callable[[float], float], angle: Callable[[float], float],
                 span: float = 1.0, lift_slope: float = 2.0 * math.pi, terms: int = 240,
                 eta_out=None) -> LiftingLine:
    """Prandtl's lifting-line equation by Glauert's method, symmetric loading.

    y = -(b/2) cos(phi), Gamma = 2 b V sum_n A_n sin(n phi), odd n, collocated
    at ``terms`` points in (0, pi/2]:

        sum_n A_n sin(n phi) (n mu + sin phi) = mu alpha sin phi,  mu = a c / (4 b)

    C_L = pi AR A_1; l = rho V Gamma; w / V = sum_n n A_n sin(n phi) / sin(phi).
    ``eta_out``: where to evaluate l and w (default 200 points root to tip).
    """
    k = np.arange(1, terms + 1)
    phi = k * math.pi / (2 * terms)
    n = 2 * k - 1
    eta = np.cos(phi)
    c = np.array([float(chord(e)) for e in eta])
    alpha = np.array([float(angle(e)) for e in eta])
    mu = lift_slope * c / (4.0 * span)
    sin_n = np.sin(np.outer(phi, n))
    matrix = sin_n * (mu[:, None] * n[None, :] + np.sin(phi)[:, None])
    coeff = np.linalg.solve(matrix, mu * alpha * np.sin(phi))
    fine = np.linspace(0.0, math.pi / 2, 20001)
    integrand = np.array([float(chord(math.cos(p))) for p in fine]) * np.sin(fine)
    area = span * float(np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(fine)))
    aspect = span * span / area
    if eta_out is None:
        eta_out = np.linspace(0.0, 0.995, 200)
    eta_out = np.asarray(eta_out, dtype=float)
    ph = np.arccos(np.clip(eta_out, -1.0, 1.0))
    s = np.sin(np.outer(ph, n))
    gamma = 2.0 * span * (s @ coeff)
    downwash = (s * n[None, :]) @ coeff / np.maximum(np.sin(ph), 1e-12)
    return LiftingLine(math.pi * aspect * coeff[0], eta_out, gamma, downwash, area)


def bemt_hover(sigma: float, lift_slope: float, theta_of_x: Callable, blades: int,
               root_cutout: float, n: int = 4000, tip_loss: bool = True):
    """Hover BEMT: returns (C_T, x, lambda(x), dC_T/dx).

    Annulus balance 4 F lam^2 x dx = 1/2 sigma a (theta x^2 - lam x) dx with
    Prandtl's F = 2/pi acos(exp(-b (1 - x) / (2 lam))) (F = 1 without tip loss).
    """
    edges = np.linspace(root_cutout, 1.0, n + 1)
    x = 0.5 * (edges[1:] + edges[:-1])
    dx = edges[1] - edges[0]
    theta = np.asarray(theta_of_x(x), dtype=float) * np.ones_like(x)
    sa = sigma * lift_slope
    F = np.ones_like(x)
    lam = np.zeros_like(x)
    for _ in range(500):
        disc = np.maximum(sa * sa + 32.0 * F * sa * theta * x, 0.0)
        lam = (-sa + np.sqrt(disc)) / (16.0 * F)
        if not tip_loss:
            break
        F_new = 2.0 / math.pi * np.arccos(np.exp(-0.5 * blades * (1.0 - x) / np.maximum(lam, 1e-9)))
        F_new = np.maximum(F_new, 1e-6)
        if np.max(np.abs(F_new - F)) < 1e-12:
            F = F_new
            break
        F = 0.5 * (F + F_new)
    dct = 0.5 * sa * (theta * x * x - lam * x)
    return float(np.sum(dct) * dx), x, lam, dct


def momentum_inflow(ct: float, mu: float = 0.0, climb_ratio: float = 0.0) -> float:
    """Glauert: lam_i with C_T = 2 lam_i sqrt(mu^2 + (lam_c + lam_i)^2), bisection."""
    if ct <= 0.0:
        return 0.0
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid * 2.0 * math.sqrt(mu * mu + (climb_ratio + mid) ** 2) > ct:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def blade_element_thrust(theta0: float, lam: float, sigma: float, lift_slope: float,
                         twist: float = 0.0, root_cutout: float = 0.0) -> float:
    """C_T of flap-locked blades in a uniform inflow lam (hover, no tip loss):

    C_T = sigma a / 2 int_xr^1 (theta(x) x^2 - lam x) dx,  theta = theta0 + twist (x - 0.75).
    """
    xr = root_cutout
    i2 = (1.0 - xr ** 3) / 3.0
    i3 = (1.0 - xr ** 4) / 4.0
    i1 = (1.0 - xr ** 2) / 2.0
    theta_part = theta0 * i2 + twist * (i3 - 0.75 * i2)
    return 0.5 * sigma * lift_slope * (theta_part - lam * i1)


def apparent_mass_response(theta_of_psi: Callable[[float], float], psi_end: float,
                           sigma: float, lift_slope: float, twist: float = 0.0,
                           root_cutout: float = 0.0, lam_start: float | None = None,
                           theta_start: float | None = None, steps_per_rad: int = 200):
    """Classical momentum theory with the apparent mass of the disk, hover.

    (8/3) rho R^3 dv/dt + 2 rho A v |v| = T(theta, v), nondimensionally

        8/(3 pi) dlam/dpsi = C_T(theta(psi), lam) - 2 lam |lam|,

    C_T from :func:`blade_element_thrust`.  Classical RK4 in psi.  The start
    state is the steady inflow at ``theta_start`` (default theta(0-)) unless
    ``lam_start`` is given.  Returns (psi, lam, C_T).
    """
    def ct(theta, lam):
        return blade_element_thrust(theta, lam, sigma, lift_slope, twist, root_cutout)

    def rhs(psi, lam):
        return (ct(theta_of_psi(psi), lam) - 2.0 * lam * abs(lam)) / APPARENT_MASS

    if lam_start is None:
        th = theta_of_psi(-1e-9) if theta_start is None else theta_start
        lo, hi = -1.0, 1.0        # steady: C_T(theta, lam) = 2 lam |lam|
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if ct(th, mid) - 2.0 * mid * abs(mid) > 0.0:
                lo = mid
            else:
                hi = mid
        lam_start = 0.5 * (lo + hi)
    count = max(int(math.ceil(psi_end * steps_per_rad)), 1)
    h = psi_end / count
    psi = np.linspace(0.0, psi_end, count + 1)
    lam = np.empty(count + 1)
    lam[0] = lam_start
    for j in range(count):
        p, y = psi[j], lam[j]
        k1 = rhs(p, y)
        k2 = rhs(p + 0.5 * h, y + 0.5 * h * k1)
        k3 = rhs(p + 0.5 * h, y + 0.5 * h * k2)
        k4 = rhs(p + h, y + h * k3)
        lam[j + 1] = y + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
    thrust = np.array([ct(theta_of_psi(p), l) for p, l in zip(psi, lam)])
    return psi, lam, thrust


def pitt_peters_time_constant(lam0: float, sigma: float, lift_slope: float,
                              root_cutout: float = 0.0) -> float:
    """One-state Pitt-Peters in hover with blade-element feedback: tau in azimuth radians.

    Linearising 8/(3 pi) lam' = C_T(lam) - 2 lam^2 about lam0, with
    dC_T/dlam = -sigma a (1 - x_r^2) / 4:  tau = (8 / 3 pi) / (4 lam0 + sigma a (1 - x_r^2) / 4).
    """
    return APPARENT_MASS / (4.0 * lam0 + sigma * lift_slope * (1.0 - root_cutout ** 2) / 4.0)
