"""Cell-list neighbour search giving a CSR pair list (j, rx, ry, r) per particle.

Cells are at least the search radius wide, so each particle looks at its 3x3
cell block. With ``period > 0`` the x direction is periodic (minimum image).
Buffers grow by doubling and are reused between steps.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dfpipe.dispatch import jit, parallel_chosen
from dfpipe.errors import SolverError


@jit
def _bounds(pos):
    """(min x, max x, min y, max y) of the particles in one pass; NaN if any coordinate is NaN."""
    x0 = x1 = pos[0, 0]
    y0 = y1 = pos[0, 1]
    for i in range(pos.shape[0]):
        x, y = pos[i, 0], pos[i, 1]
        if x != x or y != y:
            return np.nan, np.nan, np.nan, np.nan
        x0, x1 = min(x0, x), max(x1, x)
        y0, y1 = min(y0, y), max(y1, y)
    return x0, x1, y0, y1


@jit
def _sort_into_cells(pos, x0, y0, cell, ncx, ncy, period, key, count, order, xs, ys):
    """Cell of each particle (``key``), cell start offsets (``count``), particles in cell order
    (``order``) and their coordinates in that order (``xs, ys``: the pair loops then read
    neighbour candidates from consecutive memory)."""
    n = pos.shape[0]
    for i in range(n):
        x = pos[i, 0] - x0
        if period > 0.0:
            x = x - period * np.floor(x / period)
        cx = min(max(int(x / cell), 0), ncx - 1)
        cy = min(max(int((pos[i, 1] - y0) / cell), 0), ncy - 1)
        key[i] = cy * ncx + cx
    for c in range(ncx * ncy + 1):
        count[c] = 0
    for i in range(n):
        count[key[i] + 1] += 1
    for c in range(ncx * ncy):
        count[c + 1] += count[c]
    for i in range(n):
        c = key[i]
        q = count[c]
        order[q] = i
        xs[q] = pos[i, 0]
        ys[q] = pos[i, 1]
        count[c] = q + 1
    # the fill above advanced each cell's start to the next cell's: shift back by one cell
    for c in range(ncx * ncy, 0, -1):
        count[c] = count[c - 1]
    count[0] = 0


@jit(parallel=True)
def _pairs(pos, key, cstart, order, xs, ys, ncx, ncy, re, period, start, nbr, rx, ry, rr, count_only):
    """Pairs closer than ``re`` of every particle into its CSR row (``count_only``: row lengths into
    ``start[i + 1]``, the caller turns them into offsets); same visiting order as :func:`_pairs_serial`.
    Parallel build only: on one thread the single pass of :func:`_pairs_serial` does half the work."""
    n = pos.shape[0]
    re2 = re * re
    for i in prange(n):
        cx = key[i] % ncx
        cy = key[i] // ncx
        px = pos[i, 0]
        py = pos[i, 1]
        k = start[i]
        m = 0
        for oy in range(-1, 2):
            y = cy + oy
            if y < 0 or y >= ncy:
                continue
            for ox in range(-1, 2):
                if period > 0.0:
                    x = cx + ox
                    if ncx < 3 and ox != 0 and (x % ncx) == cx:
                        continue
                    x = x % ncx
                    q0, q1 = cstart[y * ncx + x], cstart[y * ncx + x + 1]
                elif ox == 0:
                    q0, q1 = cstart[y * ncx + max(cx - 1, 0)], cstart[y * ncx + min(cx + 1, ncx - 1) + 1]
                else:
                    continue
                for q in range(q0, q1):
                    j = order[q]
                    if j == i:
                        continue
                    dx = xs[q] - px
                    if period > 0.0:
                        dx -= period * np.round(dx / period)
                    dy = ys[q] - py
                    d2 = dx * dx + dy * dy
                    if d2 < re2:
                        if not count_only:
                            nbr[k + m] = j
                            rx[k + m] = dx
                            ry[k + m] = dy
                            rr[k + m] = np.sqrt(d2)
                        m += 1
        if count_only:
            start[i + 1] = m


@jit
def _pairs_serial(pos, key, cstart, order, xs, ys, ncx, ncy, re, period, start, nbr, rx, ry, rr):
    """One pass of :func:`_pairs` on one thread, writing rows in order; returns the pair count, or
    -1 (rows incomplete) once the buffers are full, so the caller grows them and calls again.

    Same pairs in the same order as :func:`_pairs` (cells row by row, each cell in cell order);
    without periodicity the three cells of a row are one run of the cell-ordered arrays."""
    n = pos.shape[0]
    re2 = re * re
    cap = nbr.shape[0]
    k = 0
    for i in range(n):
        start[i] = k
        cx = key[i] % ncx
        cy = key[i] // ncx
        px = pos[i, 0]
        py = pos[i, 1]
        for oy in range(-1, 2):
            y = cy + oy
            if y < 0 or y >= ncy:
                continue
            for ox in range(-1, 2):
                if period > 0.0:
                    x = cx + ox
                    if ncx < 3 and ox != 0 and (x % ncx) == cx:
                        continue
                    x = x % ncx
                    q0, q1 = cstart[y * ncx + x], cstart[y * ncx + x + 1]
                elif ox == 0:
                    q0, q1 = cstart[y * ncx + max(cx - 1, 0)], cstart[y * ncx + min(cx + 1, ncx - 1) + 1]
                else:
                    continue
                for q in range(q0, q1):
                    j = order[q]
                    if j == i:
                        continue
                    dx = xs[q] - px
                    if period > 0.0:
                        dx -= period * np.round(dx / period)
                    dy = ys[q] - py
                    d2 = dx * dx + dy * dy
                    if d2 < re2:
                        if k >= cap:
                            return -1
                        nbr[k] = j
                        rx[k] = dx
                        ry[k] = dy
                        rr[k] = np.sqrt(d2)
                        k += 1
    start[n] = k
    return k


# below this many particles the search runs once on one thread (the counting pass of the
# two-pass parallel search costs as much as the search itself)
SERIAL_BELOW = 4000


class NeighbourList:
    """Reusable CSR neighbour list: ``start[i]:start[i+1]`` indexes ``nbr, rx, ry, r``."""

    def __init__(self, radius: float, period: float = 0.0):
        self.radius = float(radius)
        self.period = float(period)
        self.start = np.zeros(1, np.int64)
        cap = 1
        self.nbr = np.empty(cap, np.int64)
        self.rx = np.empty(cap)
        self.ry = np.empty(cap)
        self.r = np.empty(cap)
        self._key = self._order = np.empty(0, np.int64)
        self._xs = self._ys = np.empty(0)
        self._cstart = np.empty(0, np.int64)

    def _grow(self, cap: int) -> None:
        self.nbr = np.empty(cap, np.int64)
        self.rx = np.empty(cap)
        self.ry = np.empty(cap)
        self.r = np.empty(cap)

    def _cell_buffers(self, n: int, cells: int):
        """Per-step arrays of the cell sort, kept between steps (grown with 25 % spare room)."""
        if self._key.shape[0] < n:
            m = int(n * 1.25) + 16
            self._key = np.empty(m, np.int64)
            self._order = np.empty(m, np.int64)
            self._xs = np.empty(m)
            self._ys = np.empty(m)
        if self._cstart.shape[0] < cells + 1:
            self._cstart = np.empty(int(cells * 1.25) + 16, np.int64)
        return self._key[:n], self._cstart[:cells + 1], self._order[:n], self._xs[:n], self._ys[:n]

    def build(self, pos: np.ndarray) -> None:
        n = pos.shape[0]
        cell = self.radius
        xmin, xmax, y0, ymax = _bounds(pos) if n else (0.0, 0.0, 0.0, 0.0)
        if not np.isfinite(xmax - xmin + ymax - y0):
            raise SolverError("non-finite particle position in the neighbour search")
        if self.period > 0.0:
            x0 = 0.0
            ncx = max(1, int(self.period / cell))
            cell_x = self.period / ncx
        else:
            x0 = xmin
            ncx = max(1, int((xmax - x0) / cell) + 1)
            cell_x = cell
        ncy = max(1, int((ymax - y0) / cell) + 1)
        if self.period > 0.0 and ncx < 3:
            # fewer than three periodic cells: fall back to one cell so no pair is seen twice
            ncx, cell_x = 1, self.period
        key, cstart, order, xs, ys = self._cell_buffers(n, ncx * ncy)
        _sort_into_cells(pos, x0, y0, cell_x if self.period > 0 else cell, ncx, ncy, self.period,
                         key, cstart, order, xs, ys)
        if self.start.shape[0] != n + 1:
            self.start = np.zeros(n + 1, np.int64)
        self.start[0] = 0
        if n < SERIAL_BELOW or not parallel_chosen():
            # one pass on one thread: the counting pass of the parallel search would double the work
            while _pairs_serial(pos, key, cstart, order, xs, ys, ncx, ncy, self.radius, self.period,
                                self.start, self.nbr, self.rx, self.ry, self.r) < 0:
                self._grow(max(2 * self.nbr.shape[0], 16 * n))
            return
        _pairs(pos, key, cstart, order, xs, ys, ncx, ncy, self.radius, self.period,
               self.start, self.nbr, self.rx, self.ry, self.r, True)
        np.cumsum(self.start, out=self.start)
        total = int(self.start[-1])
        if total > self.nbr.shape[0]:
            self._grow(max(total, 2 * self.nbr.shape[0]))
        _pairs(pos, key, cstart, order, xs, ys, ncx, ncy, self.radius, self.period,
               self.start, self.nbr, self.rx, self.ry, self.r, False)
