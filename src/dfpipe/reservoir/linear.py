"""Sparse systems of the semi-implicit step: assembly in numba (CSR) and a
Jacobi-preconditioned conjugate-gradient solver (serial: on a 2-core shared
machine the per-iteration thread barriers of a parallel CG cost more than they save).

Both systems are symmetric positive definite: the pressure matrix uses the pair
density (rho_i + rho_j)/2 and removes the Dirichlet (free-surface) particles from
the unknowns; the viscosity matrix is multiplied by rho_i and uses the harmonic
mean of the pair viscosities.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit, prange

from dfpipe.reservoir.kernel import weight
from dfpipe.reservoir.walls import WALL_SUMS, WS_HX, WS_HY, WS_ZL, WS_ZV

try:  # optional: algebraic multigrid preconditioner for the pressure Poisson equation
    import pyamg
except ImportError:  # pragma: no cover - falls back to Jacobi-PCG
    pyamg = None

AMG_AVAILABLE = pyamg is not None
AMG_MIN_UNKNOWNS = 4000  # below this the Jacobi-PCG is cheaper than an AMG setup (2,211 particles: 6 vs 10 ms per step)


@njit(parallel=True, cache=False)
def _row_counts(start, nbr, r, re, unknown, counts):
    n = unknown.shape[0]
    for i in prange(n):
        k = unknown[i]
        if k < 0:
            continue
        m = 1
        for q in range(start[i], start[i + 1]):
            if r[q] < re and unknown[nbr[q]] >= 0:
                m += 1
        counts[k + 1] = m


@njit(parallel=True, cache=False)
def _fill_pressure(start, nbr, r, re, unknown, rho, coef, diag_extra, ghost_n0, ws, indptr, indices, data):
    n = unknown.shape[0]
    for i in prange(n):
        k = unknown[i]
        if k < 0:
            continue
        pos = indptr[k]
        indices[pos] = k
        diag = diag_extra
        wsum = ws[i, WS_ZL]  # wall neighbours are not missing
        m = 1
        for q in range(start[i], start[i + 1]):
            w = weight(r[q], re)
            if w <= 0.0:
                continue
            wsum += w
            j = nbr[q]
            a = coef * w * 2.0 / (rho[i] + rho[j])
            diag += a
            if unknown[j] >= 0:
                indices[pos + m] = unknown[j]
                data[pos + m] = -a
                m += 1
        if ghost_n0 > 0.0 and wsum < ghost_n0:
            # missing neighbours of a particle near the free surface act as p = 0 ghosts
            diag += coef * (ghost_n0 - wsum) / rho[i]
        data[pos] = diag


@njit(parallel=True, cache=False)
def _fill_viscosity(start, nbr, r, re, eta, rho, coef_dt, ws, indptr, indices, data):
    n = eta.shape[0]
    for i in prange(n):
        pos = indptr[i]
        indices[pos] = i
        diag = rho[i] + coef_dt * eta[i] * ws[i, WS_ZV]
        m = 1
        for q in range(start[i], start[i + 1]):
            w = weight(r[q], re)
            if w <= 0.0:
                continue
            j = nbr[q]
            a = coef_dt * w * 2.0 * eta[i] * eta[j] / (eta[i] + eta[j])
            diag += a
            indices[pos + m] = j
            data[pos + m] = -a
            m += 1
        data[pos] = diag


@njit(parallel=True, cache=False)
def wall_pressure_source(gravity, ws, coef, unknown, out):
    """PPE right-hand side from the hydrostatic wall pressure p_w = p_i + rho g.(x_w - x_i):
    (c/rho) sum_w (p_w - p_i) w = c g . sum_w r_iw w, moved to the right-hand side."""
    n = unknown.shape[0]
    for i in prange(n):
        k = unknown[i]
        if k < 0:
            continue
        out[k] += coef * (gravity[0] * ws[i, WS_HX] + gravity[1] * ws[i, WS_HY])


def pressure_matrix(nl, re, unknown, n_unknown, rho, coef, diag_extra, ghost_n0=0.0, ws=None) -> sp.csr_matrix:
    """A p = b with A_ii = c sum k_ij w_ij + alpha/dt^2, A_ij = -c k_ij w_ij, k_ij = 2/(rho_i + rho_j)."""
    counts = np.zeros(n_unknown + 1, np.int64)
    _row_counts(nl.start, nl.nbr, nl.r, re, unknown, counts)
    indptr = np.cumsum(counts)
    nnz = int(indptr[-1])
    indices = np.empty(nnz, np.int64)
    data = np.empty(nnz)
    if ws is None:
        ws = np.zeros((unknown.shape[0], WALL_SUMS))
    _fill_pressure(nl.start, nl.nbr, nl.r, re, unknown, rho, coef, diag_extra, ghost_n0, ws, indptr, indices, data)
    return sp.csr_matrix((data, indices, indptr), shape=(n_unknown, n_unknown))


def viscosity_matrix(nl, re, eta, rho, coef_dt, ws) -> sp.csr_matrix:
    """(rho_i I - dt L_eta) with no-slip walls; L uses the harmonic mean of eta."""
    n = eta.shape[0]
    everyone = np.arange(n, dtype=np.int64)
    counts = np.zeros(n + 1, np.int64)
    _row_counts(nl.start, nl.nbr, nl.r, re, everyone, counts)
    indptr = np.cumsum(counts)
    nnz = int(indptr[-1])
    indices = np.empty(nnz, np.int64)
    data = np.empty(nnz)
    _fill_viscosity(nl.start, nl.nbr, nl.r, re, eta, rho, coef_dt, ws, indptr, indices, data)
    return sp.csr_matrix((data, indices, indptr), shape=(n, n))


@njit(cache=True)
def _spmv(indptr, indices, data, x, y):
    for i in range(y.shape[0]):
        s = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            s += data[q] * x[indices[q]]
        y[i] = s


@njit(cache=True)
def _dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@njit(cache=True)
def _pcg(indptr, indices, data, b, x, rtol, maxiter):
    n = b.shape[0]
    inv_diag = np.empty(n)
    for i in range(n):
        inv_diag[i] = 1.0 / data[indptr[i]]  # the diagonal is stored first in every row
    r = np.empty(n)
    z = np.empty(n)
    p = np.empty(n)
    q = np.empty(n)
    _spmv(indptr, indices, data, x, q)
    for i in range(n):
        r[i] = b[i] - q[i]
        z[i] = inv_diag[i] * r[i]
        p[i] = z[i]
    bnorm = np.sqrt(_dot(b, b))
    if bnorm == 0.0:
        for i in range(n):
            x[i] = 0.0
        return 0, 0.0
    rz = _dot(r, z)
    res = np.sqrt(_dot(r, r)) / bnorm
    it = 0
    while res > rtol and it < maxiter:
        _spmv(indptr, indices, data, p, q)
        alpha = rz / _dot(p, q)
        for i in range(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * q[i]
            z[i] = inv_diag[i] * r[i]
        rz_new = _dot(r, z)
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
        res = np.sqrt(_dot(r, r)) / bnorm
        it += 1
    return it, res


def solve_spd(a: sp.csr_matrix, b: np.ndarray, x0: np.ndarray, rtol: float, maxiter: int):
    """Jacobi-preconditioned CG from the initial guess ``x0``; returns (x, iterations, relative residual).

    Rows must store their diagonal first (both assemblers do).
    """
    x = np.array(x0, dtype=float, copy=True)
    if b.shape[0] == 0:
        return x, 0, 0.0
    it, res = _pcg(a.indptr.astype(np.int64), a.indices.astype(np.int64), a.data, b, x, rtol, maxiter)
    return x, int(it), float(res)



def _vcycle(ml, lvl, b):
    """One V(1,1)-cycle of a pyamg hierarchy from x = 0, written out so that no BLAS call is made:
    pyamg's own cycle takes vector norms through OpenBLAS, whose thread pool fights numba's
    threads on the 2-core machine (0.2 s instead of 0.01 s per solve)."""
    level = ml.levels[lvl]
    if lvl == len(ml.levels) - 1:
        return np.asarray(ml.coarse_solver(level.A, b), dtype=float).ravel()
    x = np.zeros_like(b)
    level.presmoother(level.A, x, b)
    e = _vcycle(ml, lvl + 1, level.R @ (b - level.A @ x))
    x += level.P @ e
    level.postsmoother(level.A, x, b)
    return x


def solve_spd_amg(a: sp.csr_matrix, b: np.ndarray, x0: np.ndarray, rtol: float, maxiter: int):
    """CG preconditioned by one classical (Ruge-Stuben) AMG V-cycle from pyamg, built afresh for ``a``.

    Same stopping rule as :func:`solve_spd` (||b - A x|| <= rtol ||b||, warm start from ``x0``);
    falls back to the Jacobi-PCG when pyamg is missing, the system is small, or the AMG-CG
    stalls. Returns (x, iterations, relative residual).
    """
    n = b.shape[0]
    if pyamg is None or n < AMG_MIN_UNKNOWNS:
        return solve_spd(a, b, x0, rtol, maxiter)
    bnorm = np.sqrt(_dot(b, b))
    if bnorm == 0.0:
        return np.zeros(n), 0, 0.0
    indptr, indices = a.indptr.astype(np.int64), a.indices.astype(np.int64)
    ml = pyamg.ruge_stuben_solver(a)
    x = np.array(x0, dtype=float, copy=True)
    q = np.empty(n)
    _spmv(indptr, indices, a.data, x, q)
    r = b - q
    res = np.sqrt(_dot(r, r)) / bnorm
    z = _vcycle(ml, 0, r)
    p = z.copy()
    rz = _dot(r, z)
    it = 0
    while res > rtol and it < min(maxiter, 100):
        _spmv(indptr, indices, a.data, p, q)
        alpha = rz / _dot(p, q)
        x += alpha * p
        r -= alpha * q
        res = np.sqrt(_dot(r, r)) / bnorm
        it += 1
        if res <= rtol:
            break
        z = _vcycle(ml, 0, r)
        rz_new = _dot(r, z)
        p *= rz_new / rz
        p += z
        rz = rz_new
    if not np.isfinite(res) or res > rtol:
        x2, it2, res2 = solve_spd(a, b, x if np.all(np.isfinite(x)) else x0, rtol, maxiter)
        return x2, it + it2, res2
    return x, it, float(res)
