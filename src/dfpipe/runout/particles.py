"""Particle storage, seeding from the release raster, removal and splitting."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# rows of the particle state (permuted together into cell order every step)
X, Y, UX, UY, UZ, VOL, D, ELL, DIV = range(9)
NFIELD = 9


def seed(release: np.ndarray, valid: np.ndarray, nz_cell: np.ndarray, x: np.ndarray, y: np.ndarray,
         spacing: float):
    """Particles on a square lattice of ``spacing`` over the release cells.

    Each takes the nearest cell's release thickness h (normal to the bed) as vertical
    depth d = h / cos(theta) and the volume d * spacing^2 it stands for.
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
    depth = h[ok] / nz_cell[cj[ok], ci[ok]]
    return px[ok], py[ok], depth * spacing * spacing, depth


@nb.njit(cache=True)
def keep_inside(x, y, vol, n, x0, y0, dx, dy, nxg, nyg, valid, keep):
    """Flag particles still over valid terrain; returns the volume of those leaving."""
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


@nb.njit(cache=True)
def count_splits(state, n, v_split, a_split):
    c = 0
    for i in range(n):
        v = state[VOL, i]
        if v > v_split or (a_split > 0.0 and v / state[D, i] > a_split):
            c += 1
    return c


@nb.njit(cache=True)
def split(state, n, v_split, a_split, limit):
    """Split a particle that grew too large into 4 of a quarter volume, on a square of
    half its size around it (the lattice it would have had at half the spacing), with
    its velocity and depth. Returns the new particle count (at most ``limit``)."""
    m = n
    for i in range(n):
        v = state[VOL, i]
        a = v / state[D, i]
        if not (v > v_split or (a_split > 0.0 and a > a_split)):
            continue
        if m + 3 > limit:
            break
        off = 0.25 * math.sqrt(a)
        xi, yi = state[X, i], state[Y, i]
        ell = 0.5 * state[ELL, i]
        for k in range(1, 4):
            for f in range(state.shape[0]):
                state[f, m + k - 1] = state[f, i]
        for k in range(4):
            t = i if k == 0 else m + k - 1
            state[X, t] = xi + (off if k % 2 == 0 else -off)
            state[Y, t] = yi + (off if k < 2 else -off)
            state[VOL, t] = 0.25 * v
            state[ELL, t] = ell
        m += 3
    return m
