"""Coarse-graining of particle data into depth profiles (Weinhart, Thornton, Luding & Bokhove 2012,
Granular Matter 14, 289), for boxes periodic in x and z: the kernel integrated over the periodic
cell is a 1-D Gaussian in y,

    phi(y) = exp(-(y - y_i)^2 / (2 w^2)) / (sqrt(2 pi) w A),   A = L_x L_z,

cut off at |y - y_i| > CUTOFF w (the mass it drops, 6e-5 of each particle, is not put back).
Fields at the grid points y_k (per sample):

    rho      = sum_i m_i phi_i                                  (kg/m3)
    p        = sum_i m_i v_i phi_i,   u = p / rho               (momentum, velocity)
    spin     = sum_i m_i w_i phi_i / rho                        (mass-weighted spin, 1/s)
    sig_kin  = sum_i m_i v'_i v'_i phi_i,  v'_i = v_i - u(y_i)  (kinetic stress, Pa)
    sig_con  = sum_c f_c b_c int_0^1 phi(y - y_i + s b_y) ds    (contact stress, Pa)

with f_c the force on i, b_c = x_i - x_j the branch (for a wall: from the contact point to x_i);
the line integral of the Gaussian is exact (erf). Stresses are compressive-positive (sigma_yy
balances the weight above). Granular temperature T = trace(sig_kin) / (3 rho) (m2/s2).
"""

from __future__ import annotations

import math

import numpy as np

from dfpipe.dispatch import jit

CUTOFF = 4.0
_SQ2 = math.sqrt(2.0)


@jit
def _gauss(dy, w):
    return math.exp(-0.5 * (dy / w) ** 2) / (math.sqrt(2.0 * math.pi) * w)


@jit
def density_momentum(y, v, w_spin, mass, n, grid_y, width, area, rho, mom, spin):
    """Add one sample's rho, m v and m w (3 components each) on grid_y (uniform) to the outputs."""
    ny = grid_y.shape[0]
    y0 = grid_y[0]
    dyg = grid_y[1] - grid_y[0]
    reach = CUTOFF * width
    for i in range(n):
        k0 = max(int(math.ceil((y[i] - reach - y0) / dyg)), 0)
        k1 = min(int(math.floor((y[i] + reach - y0) / dyg)), ny - 1)
        for k in range(k0, k1 + 1):
            phi = _gauss(grid_y[k] - y[i], width) / area * mass[i]
            rho[k] += phi
            for d in range(3):
                mom[k, d] += phi * v[i, d]
                spin[k, d] += phi * w_spin[i, d]


@jit
def interpolate(grid_y, field, yq):
    """Linear interpolation of a (ny, 3) field at yq (clamped to the grid); returns 3 components."""
    ny = grid_y.shape[0]
    s = (yq - grid_y[0]) / (grid_y[1] - grid_y[0])
    k = min(max(int(math.floor(s)), 0), ny - 2)
    t = min(max(s - k, 0.0), 1.0)
    return ((1 - t) * field[k, 0] + t * field[k + 1, 0], (1 - t) * field[k, 1] + t * field[k + 1, 1],
            (1 - t) * field[k, 2] + t * field[k + 1, 2])


@jit
def kinetic_stress(y, v, mass, n, grid_y, width, area, u, sig):
    """Add sum_i m_i v'_i v'_i phi_i (v' against the sample's u on the grid) to sig (ny, 3, 3)."""
    ny = grid_y.shape[0]
    y0 = grid_y[0]
    dyg = grid_y[1] - grid_y[0]
    reach = CUTOFF * width
    for i in range(n):
        u0, u1, u2 = interpolate(grid_y, u, y[i])
        f0 = v[i, 0] - u0
        f1 = v[i, 1] - u1
        f2 = v[i, 2] - u2
        k0 = max(int(math.ceil((y[i] - reach - y0) / dyg)), 0)
        k1 = min(int(math.floor((y[i] + reach - y0) / dyg)), ny - 1)
        for k in range(k0, k1 + 1):
            phi = _gauss(grid_y[k] - y[i], width) / area * mass[i]
            sig[k, 0, 0] += phi * f0 * f0
            sig[k, 0, 1] += phi * f0 * f1
            sig[k, 0, 2] += phi * f0 * f2
            sig[k, 1, 0] += phi * f1 * f0
            sig[k, 1, 1] += phi * f1 * f1
            sig[k, 1, 2] += phi * f1 * f2
            sig[k, 2, 0] += phi * f2 * f0
            sig[k, 2, 1] += phi * f2 * f1
            sig[k, 2, 2] += phi * f2 * f2


@jit
def contact_stress(y, rec, nrec, grid_y, width, area, sig):
    """Add the contacts' f b line integrals to sig (ny, 3, 3); rec rows as ``Simulation.contacts``."""
    ny = grid_y.shape[0]
    y0 = grid_y[0]
    dyg = grid_y[1] - grid_y[0]
    reach = CUTOFF * width
    for c in range(nrec):
        i = int(rec[c, 0])
        yi = y[i]
        by = rec[c, 6]
        yj = yi - by
        lo = min(yi, yj) - reach
        hi = max(yi, yj) + reach
        k0 = max(int(math.ceil((lo - y0) / dyg)), 0)
        k1 = min(int(math.floor((hi - y0) / dyg)), ny - 1)
        for k in range(k0, k1 + 1):
            if abs(by) > 1e-9 * width:
                line = (0.5 * (math.erf((grid_y[k] - yj) / (_SQ2 * width)) - math.erf((grid_y[k] - yi) / (_SQ2 * width)))
                        / by)
            else:
                line = _gauss(grid_y[k] - yi, width)
            line /= area
            for a in range(3):
                for b in range(3):
                    sig[k, a, b] += rec[c, 2 + a] * rec[c, 5 + b] * line


def new_fields(ny: int) -> dict:
    return {"rho": np.zeros(ny), "mom": np.zeros((ny, 3)), "spin": np.zeros((ny, 3)),
            "sig_kin": np.zeros((ny, 3, 3)), "sig_con": np.zeros((ny, 3, 3))}


def sample(fields: dict, sim, grid_y: np.ndarray, width: float, area: float, scratch: dict | None = None) -> dict:
    """Add one sample of ``sim`` (a ``Simulation`` whose last run recorded its contacts) to
    ``fields`` (``new_fields``); returns this sample's own fields (reused ``scratch``)."""
    ny = grid_y.size
    one = scratch if scratch is not None else new_fields(ny)
    for arr in one.values():
        arr[...] = 0.0
    y = np.ascontiguousarray(sim.x[:, 1])
    density_momentum(y, sim.v, sim.w, sim.mass, sim.n, grid_y, width, area, one["rho"], one["mom"], one["spin"])
    u = np.divide(one["mom"], one["rho"][:, None], out=np.zeros_like(one["mom"]), where=one["rho"][:, None] > 0)
    kinetic_stress(y, sim.v, sim.mass, sim.n, grid_y, width, area, u, one["sig_kin"])
    rec = sim.contacts()
    contact_stress(y, rec, rec.shape[0], grid_y, width, area, one["sig_con"])
    for key in fields:
        fields[key] += one[key]
    one["u"] = u
    return one
