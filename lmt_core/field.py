"""The induced-velocity field of the rotor plane, Eq. (11).

The plane is cut into square cells of side h = R / cells_per_radius, fixed in
the air (the rotor moves across them in forward flight and leaves disturbed
air behind).  The grid is a torus of N x N cells: a position X in the air
maps to cell floor(X / h) mod N.  It is large enough (``field_extent``) that
air re-entering at the front has been untouched for several revolutions.

Eq. (11), v^j = C^{j-1} (v^{j-1} + deposit), read with the attenuation
section: every station has its own vortex cylinder that restarts at each
blade passage, so between passages a cell's value is v_hit * C(time since the
passage).  A cell therefore stores only (v_hit, t_hit, d_hit): the value just
after its last passage, the time, and the cumulative descent of the vortex
cylinder's start face at that time.  Its value now is evaluated lazily, so a
step costs the same whatever the size of the field:

- constant C (Eq. 17): v_hit * C ** ((t - t_hit) / T_p), T_p = 2 pi / (b Omega);
- variable C: v_hit * C(x, psi, depth = (d - d_hit) / R, chi), the
  semi-infinite skewed vortex cylinder (see attenuation.py).

A blade sweeps, during one step, the region between its previous and its
present position (both with their own hub position); every cell whose centre
lies in that region is read and then receives the deposit, so a coarse
azimuth step leaves no gaps.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .attenuation import attenuation_lookup

NEVER = -1.0e300   # t_hit of a cell no blade has passed


@njit(cache=True, inline="always")
def cell_value(value_hit, time_hit, descent_hit, time_now, descent_now, variable,
               log_c, passage_period, table, skew_index, skew_weight, x, psi_wind, radius):
    """Value now of a cell last passed at ``time_hit`` (Eq. 11, lazily)."""
    if time_hit == NEVER or value_hit == 0.0:
        return 0.0
    if variable:
        depth = (descent_now - descent_hit) / radius
        return value_hit * attenuation_lookup(table, skew_index, skew_weight, x, psi_wind, depth)
    return value_hit * math.exp(log_c * (time_now - time_hit) / passage_period)


@njit(cache=True)
def sweep_read(psi_from, psi_to, hx0, hy0, hx1, hy1, radius, cell, grid, root_cutout,
               segments, tip_bands, cells_per_radius, outer, x_seg,
               field_v, field_t, field_d, time_now, descent_now, variable, log_c,
               passage_period, table, skew_index, skew_weight, psi_wind,
               scratch_index, scratch_value, scratch_seg, seg_sum, seg_count):
    """Collect the cells one blade swept from (psi_from, H0) to (psi_to, H1).

    Angles are blade azimuths in the air frame (psi = 0 along -x); H0, H1
    the hub positions in the air frame, within one grid period of the
    origin.  For every cell whose centre lies in the swept region within
    ``outer`` (m) of the hub and outside the root cutout: its value now goes
    to the scratch list with its segment (0..n-1 on the blade, n + j in
    tip-side band j), and into that segment's sum.  The attenuation factor
    is evaluated once per run of cells with the same last passage (and
    segment, for the variable C, evaluated at the segment's mid radius
    ``x_seg``).  Returns the number of cells collected.
    """
    count = 0
    capacity = scratch_index.shape[0]
    span = psi_to - psi_from
    pieces = int(math.ceil(span / (0.5 * math.pi) - 1e-12))
    if pieces < 1:
        pieces = 1
    inv_seg_width = segments / (1.0 - root_cutout)
    inv_radius = 1.0 / radius
    inv_period = 1.0 / passage_period
    root2 = (root_cutout * radius) ** 2
    outer2 = outer * outer
    cached_time = NEVER
    cached_seg = -1
    factor = 0.0
    for piece in range(pieces):
        fa = piece / pieces
        fb = (piece + 1) / pieces
        psa = psi_from + span * fa
        psb = psi_from + span * fb
        psi_station = 0.5 * (psa + psb) - psi_wind
        hax = hx0 + (hx1 - hx0) * fa
        hay = hy0 + (hy1 - hy0) * fa
        hbx = hx0 + (hx1 - hx0) * fb
        hby = hy0 + (hy1 - hy0) * fb
        eax = -math.cos(psa)
        eay = -math.sin(psa)
        ebx = -math.cos(psb)
        eby = -math.sin(psb)
        # y extent of the pie slice
        ymin = min(hay, hby, hby + outer * eay, hby + outer * eby)
        ymax = max(hay, hby, hby + outer * eay, hby + outer * eby)
        if _contains_angle(psa, psb, 1.5 * math.pi):
            ymax = hby + outer
        if _contains_angle(psa, psb, 0.5 * math.pi):
            ymin = hby - outer
        row_lo = int(math.ceil(ymin / cell - 0.5))
        row_hi = int(math.floor(ymax / cell - 0.5))
        for row in range(row_lo, row_hi + 1):
            yc = (row + 0.5) * cell
            dyb = yc - hby
            dyb2 = dyb * dyb
            disc = outer2 - dyb2
            if disc <= 0.0:
                continue
            root = math.sqrt(disc)
            lo = hbx - root
            hi = hbx + root
            # cross(e_a, P - H_a) >= 0  ->  a1 * px + c1 >= 0
            a1 = -eay
            c1 = eax * (yc - hay) + eay * hax
            if a1 > 0.0:
                lo = max(lo, -c1 / a1)
            elif a1 < 0.0:
                hi = min(hi, -c1 / a1)
            elif c1 < 0.0:
                continue
            # cross(P - H_b, e_b) > 0  ->  a2 * px + c2 > 0
            a2 = eby
            c2 = -eby * hbx - dyb * ebx
            if a2 > 0.0:
                lo = max(lo, -c2 / a2)
            elif a2 < 0.0:
                hi = min(hi, -c2 / a2)
            elif c2 <= 0.0:
                continue
            col_lo = int(math.ceil(lo / cell - 0.5))
            col_hi = int(math.floor(hi / cell - 0.5))
            grow = row
            if grow < 0:
                grow += grid
            elif grow >= grid:
                grow -= grid
            base = grow * grid
            for col in range(col_lo, col_hi + 1):
                dxb = (col + 0.5) * cell - hbx
                r2 = dxb * dxb + dyb2
                if r2 < root2 or r2 >= outer2:
                    continue
                x = math.sqrt(r2) * inv_radius
                if x < 1.0:
                    seg = int((x - root_cutout) * inv_seg_width)
                    if seg >= segments:
                        seg = segments - 1
                else:
                    band = int((x - 1.0) * cells_per_radius)
                    if band >= tip_bands:
                        continue
                    seg = segments + band
                if count >= capacity:
                    continue
                c = col
                if c < 0:
                    c += grid
                elif c >= grid:
                    c -= grid
                index = base + c
                value_hit = field_v.flat[index]
                value = 0.0
                if value_hit != 0.0:
                    time_hit = field_t.flat[index]
                    if time_hit != cached_time or (variable and seg != cached_seg):
                        cached_time = time_hit
                        cached_seg = seg
                        if variable:
                            depth = (descent_now - field_d.flat[index]) * inv_radius
                            factor = attenuation_lookup(table, skew_index, skew_weight,
                                                        x_seg[seg], psi_station, depth)
                        else:
                            factor = math.exp(log_c * (time_now - time_hit) * inv_period)
                    value = value_hit * factor
                scratch_index[count] = index
                scratch_value[count] = value
                scratch_seg[count] = seg
                seg_sum[seg] += value
                seg_count[seg] += 1
                count += 1
    return count


@njit(cache=True, inline="always")
def _contains_angle(a, b, target):
    """Whether the ccw arc from a to b (b - a < 2 pi) contains ``target`` (mod 2 pi)."""
    two_pi = 2.0 * math.pi
    offset = (target - a) % two_pi
    return offset <= (b - a)


@njit(cache=True)
def deposit(count, scratch_index, scratch_value, scratch_seg, segments, v_own, reversed_flow,
            tip_upwash, field_v, field_t, field_d, time_now, descent_now):
    """Second half of Eq. (11): each swept cell <- its value now + the blade's deposit.

    Blade cells receive v_ijk (the blade's own induced velocity at that
    segment); tip-side band cells the upwash of Eq. (14); cells in reversed
    flow receive nothing (and keep decaying from their last passage).
    """
    for j in range(count):
        seg = scratch_seg[j]
        if seg < segments:
            if reversed_flow[seg]:
                continue
            add = v_own[seg]
        else:
            add = tip_upwash[seg - segments]
        index = scratch_index[j]
        field_v.flat[index] = scratch_value[j] + add
        field_t.flat[index] = time_now
        field_d.flat[index] = descent_now


@njit(cache=True)
def value_at(px, py, hx, hy, radius, cell, grid, field_v, field_t, field_d, time_now,
             descent_now, variable, log_c, passage_period, table, skew_index, skew_weight,
             psi_wind):
    """Value now of the cell under air-frame point (px, py), hub at (hx, hy)."""
    col = int(math.floor(px / cell)) % grid
    row = int(math.floor(py / cell)) % grid
    dx = px - hx
    dy = py - hy
    x = math.sqrt(dx * dx + dy * dy) / radius
    psi = math.atan2(-dy, -dx) - psi_wind
    index = row * grid + col
    return cell_value(field_v.flat[index], field_t.flat[index], field_d.flat[index], time_now,
                      descent_now, variable, log_c, passage_period, table, skew_index,
                      skew_weight, x, psi, radius)


@njit(cache=True)
def render(image, hx, hy, heading, radius, cell, grid, field_v, field_t, field_d, time_now,
           descent_now, variable, log_c, passage_period, table, skew_index, skew_weight,
           psi_wind):
    """Top view centred on the hub: image[row, col], rows toward -x, columns toward -y.

    Hub-frame point of pixel (row, col): x = (c - row) h, y = (c - col) h with
    c = (N - 1)/2; turned by the hub heading into the air frame.
    """
    rows, cols = image.shape
    cr = 0.5 * (rows - 1)
    cc = 0.5 * (cols - 1)
    ch = math.cos(heading)
    sh = math.sin(heading)
    for r in range(rows):
        xh = (cr - r) * cell
        for c in range(cols):
            yh = (cc - c) * cell
            px = hx + ch * xh - sh * yh
            py = hy + sh * xh + ch * yh
            image[r, c] = value_at(px, py, hx, hy, radius, cell, grid, field_v, field_t, field_d,
                                   time_now, descent_now, variable, log_c, passage_period, table,
                                   skew_index, skew_weight, psi_wind)


def scratch_capacity(azimuth_step: float, cells_per_radius: int, outer_x: float) -> int:
    """Upper bound of the cells one blade sweeps in one step."""
    area = 0.5 * azimuth_step * (outer_x * cells_per_radius + 2.0) ** 2
    perimeter = 4.0 * (outer_x * cells_per_radius + 2.0)
    return int(1.5 * area + 2.0 * perimeter + 64)


def new_field(grid: int):
    """(v_hit, t_hit, d_hit) arrays of an undisturbed field."""
    return (np.zeros((grid, grid)), np.full((grid, grid), NEVER), np.zeros((grid, grid)))
