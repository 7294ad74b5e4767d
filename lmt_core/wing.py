"""Fixed-wing local momentum theory, Azuma & Kawachi (1979) Eqs. (1)-(6).

A symmetric wing of span b is the superposition of n symmetric elliptical
wings.  Elliptical wing i spans |eta| < eta_i (eta = |2y/b|), carries the
constant induced velocity Delta v_i over its span and the lift
L_i = 2 rho pi (b_i/2)^2 V Delta v_i (Eq. 1), with b_i = b eta_i.

Segment boundaries (our choice): cosine spacing from tip to root,

    eta_j = cos((j - 1) pi / (2 n)),  j = 1 .. n + 1   (eta_1 = 1, eta_{n+1} = 0),

i.e. equal steps in the Glauert angle.  It puts small elliptical wings where
the loading changes fastest (the tip) and, with the upwash correction, gives
the rectangular AR 6 wing C_L,alpha = 4.5313 against 4.5336 with equal steps
(lifting line 4.530).  Strip j is eta_{j+1} <= eta <= eta_j; it is covered by
the wings 1 .. j.

Local momentum balance of strip j (Eq. 5), per unit span, V = rho = 1
given as arguments::

    1/2 rho V^2 a [<c theta>_j - <c>_j v_j] = sum_{i<=j} 2 mbar_ji Delta v_i

with mbar_ji the strip average of rho b_i V sqrt(1 - (eta/eta_i)^2) (Eq. 6),
evaluated in closed form.  The paper takes c and theta at the strip mid point;
we take the strip averages <c>_j and <c theta>_j (Gauss-Legendre, 8 points per
strip), which reduces to the paper's for a piecewise constant planform and
makes an elliptical planform give exactly uniform downwash (with mid-point
chords the tip strip of an n = 50 elliptical wing is 6 % off).

``upwash=False`` is the paper's first approximation: v_j = sum_{i<=j} Delta v_i
(Eq. 3), a lower-triangular system marched tip to root.  ``upwash=True`` adds
the upwash each elliptical wing induces outside its span,
Delta v_i (1 - |xi| / sqrt(xi^2 - 1)) with xi = eta / eta_i (Eq. 4), averaged
over strip j in closed form.  That couples every strip to every wing; the
system is linear in Delta v and solved directly (a fixed-point iteration on
the upwash diverges).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit

__all__ = ["WingSolution", "solve_wing", "segment_boundaries"]

_GAUSS_POINTS = 8


@dataclass(frozen=True)
class WingSolution:
    """Result of :func:`solve_wing` (V = rho = 1, one side of the wing).

    Attributes
    ----------
    lift_coefficient : C_L = L / (1/2 rho V^2 S) on the wing's own area S.
    lift_total : L, the wing lift (both sides), Eq. (1).
    area : S = b * integral_0^1 c(eta) d eta (strip Gauss quadrature).
    aspect_ratio : b^2 / S.
    stations : eta at the strip mid points, ascending from root to tip.
    lift : l, lift per unit span, strip average, at ``stations`` (Eq. 5).
    downwash : v / V, strip average, at ``stations`` (Eq. 3, plus the upwash
        of the inner wings when ``upwash=True``).
    elliptic_induced : Delta v_i / V of the elliptical wings, in the same
        order as ``stations`` (wing spanning |eta| < ``elliptic_semispan``).
    elliptic_semispan : eta_i, the semispan of each elliptical wing over b/2.
    boundaries : eta_1 = 1 > ... > eta_{n+1} = 0, tip to root.
    upwash : whether the upwash outside each elliptical wing was included.
    """

    lift_coefficient: float
    lift_total: float
    area: float
    aspect_ratio: float
    stations: np.ndarray
    lift: np.ndarray
    downwash: np.ndarray
    elliptic_induced: np.ndarray
    elliptic_semispan: np.ndarray
    boundaries: np.ndarray
    upwash: bool


def segment_boundaries(segments: int) -> np.ndarray:
    """eta_j = cos((j-1) pi / (2n)), j = 1..n+1: tip (1) to root (0), Eq. (4)'s eta_i."""
    eta = np.cos(np.linspace(0.0, 0.5 * math.pi, segments + 1))
    eta[0] = 1.0
    eta[-1] = 0.0
    return eta


@njit(cache=True)
def _strip_matrices(eta):
    """Closed-form strip averages for Eqs. (5)-(6).

    Returns (mass, upwash): mass[j, i] = strip-j average of
    sqrt(eta_i^2 - eta^2) for i <= j (so mbar_ji = rho V b mass[j, i], Eq. 6)
    and upwash[j, i] = strip-j average of the induced velocity of wing i per
    unit Delta v_i: 1 inside its span (i <= j), 1 - xi / sqrt(xi^2 - 1)
    outside (i > j).
    """
    n = eta.shape[0] - 1
    mass = np.zeros((n, n))
    upwash = np.zeros((n, n))
    for j in range(n):
        hi = eta[j]
        lo = eta[j + 1]
        width = hi - lo
        for i in range(n):
            ei = eta[i]
            if i <= j:
                e2 = ei * ei
                # integral of sqrt(ei^2 - e^2) de = (e sqrt(ei^2 - e^2) + ei^2 asin(e/ei)) / 2
                g_hi = 0.5 * (hi * math.sqrt(max(e2 - hi * hi, 0.0)) + e2 * math.asin(min(hi / ei, 1.0)))
                g_lo = 0.5 * (lo * math.sqrt(max(e2 - lo * lo, 0.0)) + e2 * math.asin(min(lo / ei, 1.0)))
                mass[j, i] = (g_hi - g_lo) / width
                upwash[j, i] = 1.0
            else:
                # integral of eta / sqrt(eta^2 - ei^2) d eta = sqrt(eta^2 - ei^2)
                e2 = ei * ei
                upwash[j, i] = 1.0 - (math.sqrt(max(hi * hi - e2, 0.0))
                                      - math.sqrt(max(lo * lo - e2, 0.0))) / width
    return mass, upwash


@njit(cache=True)
def _march_tip_to_root(mass, half_ac, half_act, span):
    """First approximation (no upwash): solve Eq. (5) for Delta v_j, j = 1..n in turn."""
    n = mass.shape[0]
    dv = np.zeros(n)
    for j in range(n):
        v_known = 0.0
        m_known = 0.0
        for i in range(j):
            v_known += dv[i]
            m_known += 2.0 * span * mass[j, i] * dv[i]
        dv[j] = (half_act[j] - half_ac[j] * v_known - m_known) / (half_ac[j] + 2.0 * span * mass[j, j])
    return dv


def _evaluate(func: Callable, name: str, points: np.ndarray) -> np.ndarray:
    try:
        values = np.asarray(func(points), dtype=float)
        values = np.broadcast_to(values, points.shape).copy()
    except (TypeError, ValueError):
        values = np.array([float(func(float(p))) for p in points.ravel()]).reshape(points.shape)
    if not np.all(np.isfinite(values)):
        bad = points[~np.isfinite(values)].ravel()[0]
        raise ValueError(f"{name}: {name}({bad:g}) is not finite; must be finite for eta in [0, 1]")
    return values


def solve_wing(chord: Callable, angle: Callable, span: float = 1.0, segments: int = 50,
               lift_slope: float = 2.0 * math.pi, upwash: bool = False) -> WingSolution:
    """Fixed-wing LMT (Azuma & Kawachi Eqs. 1-6), flight speed V = 1, rho = 1.

    Parameters
    ----------
    chord : c(eta), chord in units of length, eta = |2y/b| in [0, 1]; must be > 0
        (it may vanish only at the tip point eta = 1 itself, which is never sampled).
    angle : theta(eta), geometric angle of attack incl. twist, rad.
    span : b, wing span.
    segments : n, number of elliptical wings / strips (>= 2).
    lift_slope : a, section lift-curve slope, 1/rad.
    upwash : include the upwash outside each elliptical wing (linear solve)
        instead of the paper's first approximation.
    """
    if isinstance(segments, bool) or not isinstance(segments, (int, np.integer)) or segments < 2:
        raise ValueError(f"segments: {segments!r} is not allowed; must be an integer >= 2")
    if not (isinstance(span, (int, float, np.floating, np.integer)) and math.isfinite(span) and span > 0):
        raise ValueError(f"span: {span!r} is not allowed; must be finite and > 0")
    if not (isinstance(lift_slope, (int, float, np.floating, np.integer))
            and math.isfinite(lift_slope) and lift_slope > 0):
        raise ValueError(f"lift_slope: {lift_slope!r} is not allowed; must be finite and > 0 (1/rad)")
    if not callable(chord):
        raise ValueError(f"chord: {chord!r} is not allowed; must be a callable c(eta)")
    if not callable(angle):
        raise ValueError(f"angle: {angle!r} is not allowed; must be a callable theta(eta) in rad")
    n = int(segments)
    span = float(span)
    a = float(lift_slope)

    eta = segment_boundaries(n)
    width = eta[:-1] - eta[1:]
    nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_POINTS)
    points = 0.5 * (eta[:-1] + eta[1:])[:, None] + 0.5 * width[:, None] * nodes[None, :]
    c = _evaluate(chord, "chord", points)
    if np.any(c <= 0.0):
        bad = points[c <= 0.0].ravel()[0]
        raise ValueError(f"chord: chord({bad:g}) = {c[c <= 0.0].ravel()[0]:g} is not allowed; must be > 0 "
                         "for eta in [0, 1)")
    theta = _evaluate(angle, "angle", points)
    c_mean = 0.5 * (c * weights).sum(axis=1)            # <c>_j
    ctheta_mean = 0.5 * (c * theta * weights).sum(axis=1)  # <c theta>_j

    mass, upwash_matrix = _strip_matrices(eta)
    half_ac = 0.5 * a * c_mean
    half_act = 0.5 * a * ctheta_mean
    if upwash:
        system = half_ac[:, None] * upwash_matrix + 2.0 * span * mass  # mass is lower triangular
        dv = np.linalg.solve(system, half_act)
        downwash = upwash_matrix @ dv
    else:
        dv = _march_tip_to_root(mass, half_ac, half_act, span)
        downwash = np.cumsum(dv)
    lift = 2.0 * span * (mass @ dv)                       # Eq. (5) right-hand side
    lift_total = float(np.sum(0.5 * math.pi * (span * eta[:-1]) ** 2 * dv))  # Eq. (1)
    area = span * float(np.sum(c_mean * width))
    order = slice(None, None, -1)  # tip-to-root -> root-to-tip
    return WingSolution(
        lift_coefficient=lift_total / (0.5 * area),
        lift_total=lift_total,
        area=area,
        aspect_ratio=span * span / area,
        stations=(0.5 * (eta[:-1] + eta[1:]))[order].copy(),
        lift=lift[order].copy(),
        downwash=downwash[order].copy(),
        elliptic_induced=dv[order].copy(),
        elliptic_semispan=eta[:-1][order].copy(),
        boundaries=eta,
        upwash=bool(upwash),
    )
