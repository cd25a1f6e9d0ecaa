"""Particle storage, seeding from the release raster, removal and splitting."""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from dfpipe.dispatch import jit, particle_loop

# rows of the particle state (permuted together into cell order every step)
# AREA: kinematic (Lagrangian) horizontal area, dA/dt = A div u; PERP: the spacing across
# the direction the particle is stretched in (both drive splitting along the stretch)
# VREF: the particle's volume at its creation (seeding or split), the reference of the
# entrainment split threshold
# LAREA: the area per particle its smoothing length gave (ell^2 / factor^2, factor the smoothing
# factor) right after its creation (< 0 until the first depth pass sets it), the reference of the
# isolation test
# LAM: the basal pore-pressure ratio p_b / (rho g_n h) the particle's material carries (pore_pressure;
# the constant ratio, unused, with runout.pore_pressure.model constant)
X, Y, UX, UY, UZ, VOL, D, ELL, DIV, AREA, PERP, VREF, LAREA, LAM = range(14)
N_STATE_ROWS = 14

# The state rows the neighbour passes and the kick read (views into one state array)
Rows = namedtuple("Rows", "x y ux uy uz vol d ell div")


def rows_of(state) -> Rows:
    return Rows(state[X], state[Y], state[UX], state[UY], state[UZ], state[VOL], state[D], state[ELL], state[DIV])


# When a particle splits (``_wants``): v_split, the volume ratio over its own initial volume (and
# over v_mean, the mean initial volume); a_split, the largest area V / d (m2; 0: off); stretch, the Lagrangian
# area over the cross-stretch spacing squared (0: off); v_min, the smallest daughter volume;
# inv_factor2 = 1 / smoothing factor^2 (ell^2 inv_factor2 is the area per particle); ahead, the
# area ratio of the running-ahead test (0: off)
SplitRule = namedtuple("SplitRule", "v_split v_mean a_split stretch v_min inv_factor2 ahead")


def seed(release: np.ndarray, valid: np.ndarray, nz_cell: np.ndarray, x: np.ndarray, y: np.ndarray,
         spacing: float):
    """Particles on a square lattice of ``spacing`` over the release cells.

    Each takes the nearest cell's release thickness h (normal to the bed) as vertical
    depth d = h / cos(theta); the particles of a cell share its volume d * cell area
    (or, for spacings coarser than the cells, each carries d * spacing^2).
    Returns (px, py, volume, depth).
    """
    dx = float(x[1] - x[0])
    dy = float(y[0] - y[1])
    rows, cols = np.nonzero((release > 0) & valid)
    if rows.size == 0:
        return (np.empty(0),) * 4
    xlo, xhi = x[cols].min() - dx / 2, x[cols].max() + dx / 2
    ylo, yhi = y[rows].min() - dy / 2, y[rows].max() + dy / 2
    gx = np.arange(xlo + spacing / 2, xhi, spacing)
    gy = np.arange(ylo + spacing / 2, yhi, spacing)
    px, py = np.meshgrid(gx, gy)
    px, py = px.ravel(), py.ravel()
    ci = np.clip(np.floor((px - x[0]) / dx + 0.5).astype(np.int64), 0, len(x) - 1)
    cj = np.clip(np.floor((y[0] - py) / dy + 0.5).astype(np.int64), 0, len(y) - 1)
    h = release[cj, ci]
    ok = (h > 0) & valid[cj, ci]
    px, py, ci, cj = px[ok], py[ok], ci[ok], cj[ok]
    depth = h[ok] / nz_cell[cj, ci]
    if spacing <= min(dx, dy) * (1 + 1e-9):
        # every release cell holds >= 1 particle: share the cell's volume exactly, so the
        # particles carry the release raster's volume to round-off
        flat = cj * len(x) + ci
        count = np.bincount(flat, minlength=len(x) * len(y))[flat]
        return px, py, depth * dx * dy / count, depth
    return px, py, depth * spacing * spacing, depth


@jit
def keep_inside(x, y, vol, n, grid, valid, keep):
    """Flag particles still over valid terrain (``valid`` flat on the ``bed.TerrainGrid`` grid);
    returns the volume of those leaving."""
    x0, y0, dx, dy, nxg, nyg = grid.x0, grid.y0, grid.dx, grid.dy, grid.nx, grid.ny
    out = 0.0
    for i in range(n):
        fi = (x[i] - x0) / dx + 0.5
        fj = (y0 - y[i]) / dy + 0.5
        ok = 0.0 <= fi < nxg and 0.0 <= fj < nyg
        if ok:
            ok = valid[int(fj) * nxg + int(fi)] != 0
        keep[i] = ok
        if not ok:
            out += vol[i]
    return out


@jit
def compact(state, keep, n):
    """Drop the particles not flagged in ``keep`` (order kept); returns the new count."""
    m = 0
    for i in range(n):
        if keep[i]:
            if m != i:
                for f in range(state.shape[0]):
                    state[f, m] = state[f, i]
            m += 1
    return m


@nb.njit(inline="always")
def _area(state, i, inv_factor2):
    """Area for the stretch split: the Lagrangian one, or that of ell where it is larger."""
    return max(state[AREA, i], state[ELL, i] * state[ELL, i] * inv_factor2)


@nb.njit(inline="always")
def _wants(state, i, rule):
    """0: keep; 4: grown by entrainment (volume, v_split times its own initial volume) or
    area; 2: stretched in one direction, or running ahead of its neighbours. A volume split
    also needs v_split times the mean initial volume v_mean, and no split goes below v_min:
    thin particles entrain fast relative to their volume and splitting them cascades into a
    stiff, unstable swarm.

    Running ahead: the area per particle that ell says (ell^2 / factor^2, i.e. 1 / n or V / d)
    grew past ``ahead`` times its value at the particle's creation (LAREA), its cross-stretch
    spacing squared and its Lagrangian area. A front particle that outruns its neighbours sees
    ever fewer of them: its div u, and so its Lagrangian area, stop growing, but its ell does
    not. Inside the flow the two areas agree and the Lagrangian test decides. The creation
    reference keeps a resting release's edges and corners, which start at 1.35 and 2.06
    lattice areas (ell 1.16 and 1.44 times the interior's), whole. ``rule``: a ``SplitRule``."""
    v_split, v_mean, a_split, stretch = rule.v_split, rule.v_mean, rule.a_split, rule.stretch
    v_min, inv_factor2, ahead = rule.v_min, rule.inv_factor2, rule.ahead
    v = state[VOL, i]
    if v < 4.0 * v_min:
        return 0
    if v > v_split * max(state[VREF, i], v_mean) or (a_split > 0.0 and v / state[D, i] > a_split):
        return 4
    if stretch > 0.0 and v > v_min:
        p2 = state[PERP, i] ** 2
        if state[AREA, i] > stretch * p2:
            return 2
        ref = state[LAREA, i]
        ell_area = state[ELL, i] * state[ELL, i] * inv_factor2
        if ahead > 0.0 and ref > 0.0 and ell_area > ahead * max(ref, p2, state[AREA, i]):
            return 2
    return 0


@particle_loop()
def set_reference_area(larea, ell, n, inv_factor2, ell_lim):
    """LAREA of the particles created since the last depth pass (marked < 0), once their ell
    is free: a particle held at the step's growth limit ell_lim (at the first step 1.1 times
    the initial ell, below a resting edge's 1.16 and a corner's 1.44) waits, or the reference
    would be too small and the edge would split as soon as the limit rises. A particle that
    sits at the hard cap (max_smoothing_ratio) never gets one: its ell cannot grow, so the
    ahead test could not fire for it anyway."""
    for i in nb.prange(n):
        if larea[i] < 0.0 and ell[i] < ell_lim * (1.0 - 1e-12):
            larea[i] = ell[i] * ell[i] * inv_factor2


@jit
def count_splits(state, n, rule):
    c = 0
    for i in range(n):
        c += _wants(state, i, rule) > 0
    return c


@jit
def split(state, n, rule, sxx, syy, sxy, cell, no_split, limit):
    """Split particles that grew too large (volume or area past their thresholds) into 4 of
    a quarter volume on a square of half their size, and particles stretched to an aspect
    ratio past ``stretch`` into 2 along the stretch direction (largest eigenvector of the
    strain rate), so the resolution follows the flow. Daughters keep velocity and depth.
    Particles in cells flagged in ``no_split`` (next to gauge lines) wait, so that no
    daughter is placed across a line uncounted.
    Returns the new particle count (at most ``limit``)."""
    m = n
    for i in range(n):
        kind = _wants(state, i, rule)
        if kind == 0 or no_split[cell[i]] > 0:
            continue
        if m + kind - 1 > limit:
            break
        v = state[VOL, i]
        xi, yi = state[X, i], state[Y, i]
        for k in range(1, kind):
            for f in range(state.shape[0]):
                state[f, m + k - 1] = state[f, i]
        if kind == 4:
            off = 0.25 * math.sqrt(v / state[D, i])
            ell = 0.5 * state[ELL, i]
            for k in range(4):
                t = i if k == 0 else m + k - 1
                state[X, t] = xi + (off if k % 2 == 0 else -off)
                state[Y, t] = yi + (off if k < 2 else -off)
                state[VOL, t] = 0.25 * v
                state[VREF, t] = 0.25 * v
                state[LAREA, t] = -1.0
                state[ELL, t] = ell
                state[AREA, t] = 0.25 * state[AREA, i] if k > 0 else state[AREA, t]
                state[PERP, t] = 0.5 * state[PERP, i] if k > 0 else state[PERP, t]
            state[AREA, i] *= 0.25
            state[PERP, i] *= 0.5
        else:
            if sxx[i] * sxx[i] + syy[i] * syy[i] + 2.0 * sxy[i] * sxy[i] > 0.0:
                ang = 0.5 * math.atan2(2.0 * sxy[i], sxx[i] - syy[i])
            else:  # no neighbour, no strain rate: along the path
                ang = math.atan2(state[UY, i], state[UX, i])
            off = 0.25 * _area(state, i, rule.inv_factor2) / state[PERP, i]
            ex, ey = off * math.cos(ang), off * math.sin(ang)
            t = m
            state[X, i], state[Y, i] = xi + ex, yi + ey
            state[X, t], state[Y, t] = xi - ex, yi - ey
            # daughters sample the linear velocity field u +- S e (S the strain rate): keeps the
            # stretching flow resolved and conserves momentum (the two offsets cancel)
            dux = sxx[i] * ex + sxy[i] * ey
            duy = sxy[i] * ex + syy[i] * ey
            state[UX, i] += dux
            state[UY, i] += duy
            state[UX, t] -= dux
            state[UY, t] -= duy
            for q in (i, t):
                state[VOL, q] = 0.5 * v
                state[VREF, q] = 0.5 * v
                state[LAREA, q] = -1.0
                state[AREA, q] = 0.5 * state[AREA, q] if q == t else state[AREA, q]
                state[ELL, q] = state[ELL, q] * 0.7071067811865476
            state[AREA, i] *= 0.5
        m += kind - 1
    return m


@particle_loop()
def stretch_area(area, div, n, dt):
    for i in nb.prange(n):
        area[i] *= math.exp(min(max(div[i] * dt, -0.5), 0.5))
