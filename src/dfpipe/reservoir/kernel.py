"""MPS weight function, lattice reference values and wall weight tables.

Lengths in this module are in units of the particle spacing l0 unless a
function takes ``l0``. The wall tables follow the polygon-wall idea of Harada
et al. (2008): the wall is replaced by a virtual semi-infinite square lattice
whose first layer lies 0.5 l0 behind the wall surface, and every sum a fluid
particle would take over that lattice is tabulated once as a function of its
distance to the wall.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dfpipe.dispatch import jit


@jit(inline="always")
def weight(r, re):
    """Koshizuka-Oka weight w = re/r - 1 for 0 < r < re, else 0."""
    if r <= 0.0 or r >= re:
        return 0.0
    return re / r - 1.0


@jit
def pair_weights(r, re, out):
    """out[q] = weight(r[q], re) for every pair of a neighbour list: computed once per list and
    read by every operator of that radius (one division per pair instead of one per operator)."""
    for q in range(out.shape[0]):
        out[q] = weight(r[q], re)


def _lattice_offsets(re: float):
    k = int(np.ceil(re)) + 1
    ix, iy = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1))
    ix, iy = ix.ravel().astype(float), iy.ravel().astype(float)
    keep = (ix != 0) | (iy != 0)
    return ix[keep], iy[keep]


def lattice_reference(re: float) -> tuple[float, float]:
    """n0 and lambda (in l0^2) of a perfect 2-D square lattice for radius re (in l0)."""
    ix, iy = _lattice_offsets(re)
    r = np.hypot(ix, iy)
    w = np.where(r < re, re / r - 1.0, 0.0)
    n0 = float(w.sum())
    lam = float((r**2 * w).sum() / n0)
    return n0, lam


# rows of the wall table
Z_DENSITY, Z_LAPLACIAN, H_LAPLACIAN, G_GRADIENT, M_NORMAL, M_TANGENT = range(6)


def _wall_sums(dist: float, re_n: float, re_g: float, re_lap: float) -> np.ndarray:
    """Sums over the virtual wall lattice seen by a particle at ``dist`` from a flat wall (y = 0)."""
    k = int(np.ceil(max(re_n, re_g, re_lap))) + 2
    ix, iy = np.meshgrid(np.arange(-k, k + 1, dtype=float), np.arange(0, k + 1, dtype=float))
    dx = ix.ravel()
    dy = dist + 0.5 + iy.ravel()  # particle minus virtual particle, along the wall normal (> 0)
    r = np.hypot(dx, dy)
    wn = np.where(r < re_n, re_n / r - 1.0, 0.0)
    wl = np.where(r < re_lap, re_lap / r - 1.0, 0.0)
    wg = np.where(r < re_g, re_g / r - 1.0, 0.0)
    return np.array([
        wn.sum(),                      # number density contribution
        wl.sum(),                      # Laplacian-radius weight sum (no-slip viscosity)
        (wl * dy).sum(),               # sum w |dy| (hydrostatic wall pressure in the PPE), times l0
        (wg * dy / r**2).sum(),        # sum w |dy|/r^2 (gradient/divergence), divided by l0
        (wg * dy**2 / r**2).sum(),     # normal-normal second moment
        (wg * dx**2 / r**2).sum(),     # tangent-tangent second moment
    ])


@dataclass(frozen=True)
class Reference:
    """Radii (in l0), lattice reference values and wall tables of one MPS set-up."""

    re_n: float
    re_g: float
    re_lap: float
    n0_n: float
    n0_g: float
    n0_lap: float
    lam: float
    table: np.ndarray  # (6, samples) wall sums at distances table_dx * k (in l0)
    table_dx: float

    @property
    def lap_coef(self) -> float:
        """2d/(lambda n0) in units of 1/l0^2."""
        return 4.0 / (self.lam * self.n0_lap)


def make_reference(re_n: float = 2.1, re_g: float = 2.1, re_lap: float = 3.1, samples: int = 400) -> Reference:
    """Reference values and wall tables; radii in units of l0."""
    n0_n, _ = lattice_reference(re_n)
    n0_g, _ = lattice_reference(re_g)
    n0_lap, lam = lattice_reference(re_lap)
    rmax = max(re_n, re_g, re_lap)
    dx = rmax / (samples - 1)
    table = np.stack([_wall_sums(k * dx, re_n, re_g, re_lap) for k in range(samples)], axis=1)
    return Reference(re_n, re_g, re_lap, n0_n, n0_g, n0_lap, lam, np.ascontiguousarray(table), dx)


@jit(inline="always")
def table_value(table, row, dist, inv_dx):
    """Linear interpolation of one wall-table row at ``dist`` (in l0)."""
    s = dist * inv_dx
    if s <= 0.0:
        return table[row, 0]
    k = int(s)
    last = table.shape[1] - 1
    if k >= last:
        return table[row, last]
    f = s - k
    return (1.0 - f) * table[row, k] + f * table[row, k + 1]
