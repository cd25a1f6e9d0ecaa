"""Sparse systems of the semi-implicit step: assembly in numba (CSR), a Jacobi-preconditioned
conjugate-gradient solver, and for the pressure an AMG-preconditioned CG whose hierarchy and
buffers are kept across steps (:class:`PressureSolver`). The CG kernels are serial: on a 2-core
shared machine the per-iteration thread barriers of a parallel CG cost more than they save.

Both systems are symmetric positive definite: the pressure matrix uses the pair
density (rho_i + rho_j)/2 and gives the Dirichlet (free-surface) particles identity rows
decoupled from the rest; the viscosity matrix is multiplied by rho_i and uses the harmonic
mean of the pair viscosities.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import scipy.sparse as sp
from numba import prange

from dfpipe.dispatch import jit, particle_loop

from dfpipe.reservoir.walls import WS_HX, WS_HY, WS_ZL, WS_ZV

# Optional: algebraic multigrid preconditioner for the pressure Poisson equation, imported when a
# system first reaches AMG_MIN_UNKNOWNS (importing pyamg costs about 0.12 s of a process start, and
# the small cases never use it); without it the Jacobi-PCG serves.
AMG_AVAILABLE = importlib.util.find_spec("pyamg") is not None


def _pyamg():
    import pyamg

    return pyamg
# CSR index type of the CG kernels: unsigned, so numba's loads skip the negative-index wrap-around
# test (sparse products and Gauss-Seidel sweeps run 1.6-2x faster than with int64)
INDEX = np.uint32
INDEX_MAX = int(np.iinfo(INDEX).max)  # the most CSR entries a system may have
# below this the Jacobi-PCG is cheaper than AMG with a kept hierarchy. The reservoir section at
# l0 = 0.02 m (1,446 particles, 1 thread, interleaved 20-step batches on a loaded machine, CPU time):
# Jacobi 51.9 CG iterations and 9.9 ms a step, AMG 4.2 iterations (15 builds in 600 steps) and
# 3.55 ms, pressures within 3e-6 p_max after 200 steps. (The 1 m x 2 m dam break, a faster-changing
# particle set, had favoured Jacobi at 2,211 particles: 3.6 vs 4.6 s to t = 0.8 s.)
AMG_MIN_UNKNOWNS = 1000


@particle_loop(fastmath=False)
def _row_counts(start, w, counts):
    for i in prange(counts.shape[0] - 1):
        m = 1
        for q in range(start[i], start[i + 1]):
            if w[q] > 0.0:  # the test of the fill: no slot left unwritten
                m += 1
        counts[i + 1] = m


@particle_loop(fastmath=False)
def _fill_viscosity(start, nbr, wl, eta, rho, coef_dt, ws, indptr, indices, data):
    n = eta.shape[0]
    for i in prange(n):
        pos = indptr[i]
        indices[pos] = i
        diag = rho[i] + coef_dt * eta[i] * ws[i, WS_ZV]
        m = 1
        for q in range(start[i], start[i + 1]):
            w = wl[q]
            if w <= 0.0:
                continue
            j = nbr[q]
            a = coef_dt * w * 2.0 * eta[i] * eta[j] / (eta[i] + eta[j])
            diag += a
            indices[pos + m] = j
            data[pos + m] = -a
            m += 1
        data[pos] = diag


def viscosity_matrix(nl, wl, eta, rho, coef_dt, ws) -> sp.csr_matrix:
    """(rho_i I - dt L_eta) with no-slip walls as a scipy matrix (a copy; diagnostics and tests); L uses
    the harmonic mean of eta. ``wl``: the pair weights of ``nl`` for re_lap (kernel.pair_weights).
    The solver assembles the same matrix in place (:class:`ViscositySolver`)."""
    vs = ViscositySolver()
    vs.assemble(nl, wl, eta, rho, coef_dt, ws)
    n, nnz = vs.n, vs.nnz
    return sp.csr_matrix((vs.data[:nnz].copy(), vs.indices[:nnz].copy(), vs.indptr[:n + 1].copy()), shape=(n, n))


@jit
def _offsets(counts, indptr):
    """indptr = cumulative sum of the row lengths ``counts`` (counts[0] = 0), in the CSR index type."""
    total = 0
    for i in range(counts.shape[0]):
        total += counts[i]
        indptr[i] = total


class ViscositySolver:
    """The implicit viscous step of one particle set, step after step: the matrix of
    :func:`viscosity_matrix` assembled into CSR arrays kept (with spare room) between steps, and one
    Jacobi-PCG per velocity component in kept work arrays (no scipy matrix, no per-step allocation
    beyond growth; the same arithmetic as ``solve_spd(viscosity_matrix(...))``)."""

    def __init__(self):
        self.counts = np.zeros(1, np.int64)
        self.indptr = np.zeros(1, INDEX)
        self.indices = np.zeros(0, INDEX)
        self.data = np.zeros(0)
        self.work = np.zeros((5, 0))
        self.n = self.nnz = 0

    def assemble(self, nl, wl, eta, rho, coef_dt, ws) -> None:
        """(rho_i I - dt L_eta) with no-slip walls (``coef_dt`` = dt times the Laplacian coefficient)."""
        n = eta.shape[0]
        self.n = n
        if self.counts.shape[0] < n + 1:
            m = int(n * 1.25) + 16
            self.counts = np.zeros(m + 1, np.int64)
            self.indptr = np.zeros(m + 1, INDEX)
            self.work = np.empty((5, m))
        counts, indptr = self.counts[:n + 1], self.indptr[:n + 1]
        counts[0] = 0
        _row_counts(nl.start, wl, counts)
        _offsets(counts, indptr)
        self.nnz = int(indptr[n])
        if self.nnz >= INDEX_MAX:
            raise ValueError(f"viscosity matrix with {self.nnz} entries exceeds the {INDEX.__name__} CSR index")
        self.indices = _grown(self.indices, self.nnz)
        self.data = _grown(self.data, self.nnz)
        _fill_viscosity(nl.start, nl.nbr, wl, eta, rho, coef_dt, ws, indptr, self.indices, self.data)

    def solve(self, b: np.ndarray, x: np.ndarray, rtol: float, maxiter: int) -> tuple[int, float]:
        """Jacobi-PCG from the initial guess in ``x`` (overwritten with the solution); returns
        (iterations, relative residual)."""
        n, nnz = self.n, self.nnz
        w = self.work[:, :n]
        it, res = _pcg_jacobi(self.indptr[:n + 1], self.indices[:nnz], self.data[:nnz], b, x, rtol, maxiter,
                              w[0], w[1], w[2], w[3], w[4])
        return int(it), float(res)


@jit
def _spmv(indptr, indices, data, x, y):
    for i in range(y.shape[0]):
        s = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            s += data[q] * x[indices[q]]
        y[i] = s


@jit
def _dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


def _pcg(indptr, indices, data, b, x, rtol, maxiter):
    n = b.shape[0]
    work = np.empty((5, n))
    return _pcg_jacobi(indptr, indices, data, b, x, rtol, maxiter, work[0], work[1], work[2], work[3], work[4])


def solve_spd(a: sp.csr_matrix, b: np.ndarray, x0: np.ndarray, rtol: float, maxiter: int):
    """Jacobi-preconditioned CG from the initial guess ``x0``; returns (x, iterations, relative residual)."""
    x = np.array(x0, dtype=float, copy=True)
    if b.shape[0] == 0:
        return x, 0, 0.0
    it, res = _pcg(a.indptr.astype(INDEX), a.indices.astype(INDEX), a.data, b, x, rtol, maxiter)
    return x, int(it), float(res)


# -- pressure Poisson solves kept across steps -----------------------------------------------------
#
# The pressure system has one row per particle: a free-surface (Dirichlet, p = 0) particle gets an
# identity row (scaled like an interior diagonal) and a zero right-hand side, so the system is
# block-diagonal diag(A_interior, D_surface), its solution on the interior is that of the reduced
# system, and its size changes only when particles are added or removed. That lets one AMG
# hierarchy serve many steps.


@particle_loop(fastmath=False)
def _pressure_row_pointers(start, nbr, wl, surface, indptr):
    n = surface.shape[0]
    for i in prange(n):
        m = 1
        if not surface[i]:
            for q in range(start[i], start[i + 1]):
                # same test as the fill (weight > 0), so no slot is left unwritten
                if wl[q] > 0.0 and not surface[nbr[q]]:
                    m += 1
        indptr[i + 1] = m
    indptr[0] = 0
    for i in range(n):
        indptr[i + 1] += indptr[i]


@particle_loop(fastmath=False)
def _fill_pressure_rows(start, nbr, wl, surface, rho, coef, diag_extra, ghost_n0, surface_diag, ws,
                        indptr, indices, data):
    n = surface.shape[0]
    for i in prange(n):
        pos = indptr[i]
        indices[pos] = i
        if surface[i]:
            data[pos] = surface_diag / rho[i] + diag_extra
            continue
        diag = diag_extra
        wsum = ws[i, WS_ZL]  # wall neighbours are not missing
        m = 1
        for q in range(start[i], start[i + 1]):
            w = wl[q]
            if w <= 0.0:
                continue
            wsum += w
            j = nbr[q]
            a = coef * w * 2.0 / (rho[i] + rho[j])
            diag += a
            if not surface[j]:
                indices[pos + m] = j
                data[pos + m] = -a
                m += 1
        if ghost_n0 > 0.0 and wsum < ghost_n0:
            # missing neighbours of a particle near the free surface act as p = 0 ghosts
            diag += coef * (ghost_n0 - wsum) / rho[i]
        data[pos] = diag


@jit
def pressure_rhs(div, nd, n0, dt, div_weight, relaxation, surface, relaxed, alpha_old, p_old, gravity, ws, coef, b):
    """b_i = -w_div div_i/dt + gamma (n_i - n0)/(n0 dt^2) [where ``relaxed``] + c g.sum_w r_iw w
    [+ alpha_old p_old_i]; 0 on the free surface.

    The wall term is the hydrostatic wall pressure p_w = p_i + rho g.(x_w - x_i) moved to the
    right-hand side: (c/rho) sum_w (p_w - p_i) w = c g.sum_w r_iw w. ``alpha_old`` = alpha/dt^2
    makes the quasi-compressible term incremental, alpha (p - p_old)/dt^2 (0: alpha p/dt^2, as
    assembled; the sum is then formed in the order it always was). ``div`` may be ``b`` itself."""
    for i in range(b.shape[0]):
        if surface[i]:
            b[i] = 0.0
        else:
            v = -div_weight * div[i] / dt
            if relaxed[i]:
                v += relaxation * (nd[i] - n0) / (n0 * dt * dt)
            v += coef * (gravity[0] * ws[i, WS_HX] + gravity[1] * ws[i, WS_HY])
            if alpha_old != 0.0:
                v += alpha_old * p_old[i]
            b[i] = v


@jit
def _inverse_diagonal(indptr, indices, data, out):
    for i in range(out.shape[0]):
        q = indptr[i]
        if indices[q] != i:  # both assemblers store the diagonal first; other matrices are searched
            for t in range(indptr[i], indptr[i + 1]):
                if indices[t] == i:
                    q = t
        out[i] = 1.0 / data[q]


@jit
def _gs_sweep(ptr, idx, dat, dinv, x, b, forward):
    """One Gauss-Seidel sweep, x_i += (b_i - A_i x)/a_ii row by row, forward or backward."""
    n = b.shape[0]
    if forward:
        for i in range(n):
            s = b[i]
            for q in range(ptr[i], ptr[i + 1]):
                s -= dat[q] * x[idx[q]]
            x[i] += s * dinv[i]
    else:
        for i in range(n - 1, -1, -1):
            s = b[i]
            for q in range(ptr[i], ptr[i + 1]):
                s -= dat[q] * x[idx[q]]
            x[i] += s * dinv[i]


@jit
def _down(ptr, idx, dat, dinv, x, b, pptr, pidx, pdat, bc):
    """x = SGS(0; b); bc = P^T (b - A x)."""
    n = b.shape[0]
    for i in range(n):
        x[i] = 0.0
    _gs_sweep(ptr, idx, dat, dinv, x, b, True)
    _gs_sweep(ptr, idx, dat, dinv, x, b, False)
    for k in range(bc.shape[0]):
        bc[k] = 0.0
    for i in range(n):
        s = b[i]
        for q in range(ptr[i], ptr[i + 1]):
            s -= dat[q] * x[idx[q]]
        for q in range(pptr[i], pptr[i + 1]):
            bc[pidx[q]] += pdat[q] * s


@jit
def _up(ptr, idx, dat, dinv, x, b, pptr, pidx, pdat, xc):
    """x += P xc, then SGS from x."""
    n = b.shape[0]
    for i in range(n):
        s = 0.0
        for q in range(pptr[i], pptr[i + 1]):
            s += pdat[q] * xc[pidx[q]]
        x[i] += s
    _gs_sweep(ptr, idx, dat, dinv, x, b, True)
    _gs_sweep(ptr, idx, dat, dinv, x, b, False)


@jit(inline="always")
def _level_matrix(lv, meta, a0_ptr, a0_idx, a0_dat, a_ptr, a_idx, a_dat):
    """CSR arrays of level ``lv``: the current matrix on level 0, the stored Galerkin ones below."""
    n = meta[lv, 0]
    if lv == 0:
        return a0_ptr[0:n + 1], a0_idx[0:], a0_dat[0:]
    ap, az = meta[lv, 2], meta[lv, 3]
    return a_ptr[ap:ap + n + 1], a_idx[az:], a_dat[az:]


@jit
def _vcycle(meta, a0_ptr, a0_idx, a0_dat, a_ptr, a_idx, a_dat, p_ptr, p_idx, p_dat, dinv, cinv, vx, vb,
            r_in, z_out):
    """z = B r for one V(1,1)-cycle with symmetric Gauss-Seidel on every level and a pseudo-inverse
    on the coarsest. Level 0 uses the matrix given (a0_*), levels >= 1 the stored Galerkin ones.
    ``meta[l]`` = (size, vector offset, A row-pointer offset, A entry offset, P row-pointer offset,
    P entry offset); P of level l maps level l+1 to level l, restriction is P^T."""
    nlev = meta.shape[0]
    n0 = meta[0, 0]
    for i in range(n0):
        vb[i] = r_in[i]
    for lv in range(nlev - 1):
        n, o, oc, nc = meta[lv, 0], meta[lv, 1], meta[lv + 1, 1], meta[lv + 1, 0]
        pp, pz = meta[lv, 4], meta[lv, 5]
        ptr, idx, dat = _level_matrix(lv, meta, a0_ptr, a0_idx, a0_dat, a_ptr, a_idx, a_dat)
        _down(ptr, idx, dat, dinv[o:o + n], vx[o:o + n], vb[o:o + n],
              p_ptr[pp:pp + n + 1], p_idx[pz:], p_dat[pz:], vb[oc:oc + nc])
    n, o = meta[nlev - 1, 0], meta[nlev - 1, 1]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += cinv[i, j] * vb[o + j]
        vx[o + i] = s
    for lv in range(nlev - 2, -1, -1):
        n, o, oc, nc = meta[lv, 0], meta[lv, 1], meta[lv + 1, 1], meta[lv + 1, 0]
        pp, pz = meta[lv, 4], meta[lv, 5]
        ptr, idx, dat = _level_matrix(lv, meta, a0_ptr, a0_idx, a0_dat, a_ptr, a_idx, a_dat)
        _up(ptr, idx, dat, dinv[o:o + n], vx[o:o + n], vb[o:o + n],
            p_ptr[pp:pp + n + 1], p_idx[pz:], p_dat[pz:], vx[oc:oc + nc])
    for i in range(n0):
        z_out[i] = vx[i]


@jit
def _pcg_amg(indptr, indices, data, b, x, rtol, maxiter, meta, a_ptr, a_idx, a_dat, p_ptr, p_idx, p_dat,
             dinv, cinv, vx, vb, r, z, p, q):
    """CG preconditioned by :func:`_vcycle`; same stopping rule as :func:`_pcg`. Returns (iterations, residual)."""
    n = b.shape[0]
    _inverse_diagonal(indptr, indices, data, dinv[:n])  # the level-0 smoother uses the current matrix
    bnorm = np.sqrt(_dot(b, b))
    if bnorm == 0.0:
        for i in range(n):
            x[i] = 0.0
        return 0, 0.0
    _spmv(indptr, indices, data, x, q)
    rr = 0.0
    for i in range(n):
        r[i] = b[i] - q[i]
        rr += r[i] * r[i]
    res = np.sqrt(rr) / bnorm
    it = 0
    if res <= rtol:
        return 0, res
    _vcycle(meta, indptr, indices, data, a_ptr, a_idx, a_dat, p_ptr, p_idx, p_dat, dinv, cinv, vx, vb, r, z)
    rz = 0.0
    for i in range(n):
        p[i] = z[i]
        rz += r[i] * z[i]
    while it < maxiter:
        _spmv(indptr, indices, data, p, q)
        alpha = rz / _dot(p, q)
        rr = 0.0
        for i in range(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * q[i]
            rr += r[i] * r[i]
        res = np.sqrt(rr) / bnorm
        it += 1
        if res <= rtol or not np.isfinite(res):
            break
        _vcycle(meta, indptr, indices, data, a_ptr, a_idx, a_dat, p_ptr, p_idx, p_dat, dinv, cinv, vx, vb, r, z)
        rz_new = _dot(r, z)
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
    return it, res


class AMGHierarchy:
    """A classical (Ruge-Stuben) AMG hierarchy from pyamg, flattened into arrays for the numba V-cycle.

    Its finest-level matrix is not stored: the V-cycle smooths and takes residuals with the matrix
    of the solve, so a hierarchy built for an earlier matrix of the same size still preconditions
    the current one. With symmetric Gauss-Seidel before and after the coarse correction and R = P^T
    the V-cycle is a symmetric positive definite operator for any SPD finest matrix (the smoother
    converges for it and the stored coarse matrices are SPD), so CG stays valid; only the iteration
    count grows as the matrix drifts from the one the hierarchy was built for.
    """

    def __init__(self, a: sp.csr_matrix):
        if not AMG_AVAILABLE:  # pragma: no cover
            raise RuntimeError("pyamg is not installed")
        levels = _pyamg().ruge_stuben_solver(sp.csr_matrix(a, copy=True)).levels
        nlev = len(levels)
        self.size = a.shape[0]
        sizes = [lv.A.shape[0] for lv in levels]
        coarse_a = [levels[k].A.tocsr() for k in range(1, nlev)]
        prol = [levels[k].P.tocsr() for k in range(nlev - 1)]
        meta = np.zeros((nlev, 6), np.int64)
        meta[:, 0] = sizes
        meta[1:, 1] = np.cumsum(sizes)[:-1]
        for k in range(1, nlev):
            prev = coarse_a[k - 2] if k >= 2 else None
            meta[k, 2] = meta[k - 1, 2] + (prev.shape[0] + 1 if prev is not None else 0)
            meta[k, 3] = meta[k - 1, 3] + (prev.nnz if prev is not None else 0)
        for k in range(1, nlev - 1):
            meta[k, 4] = meta[k - 1, 4] + prol[k - 1].shape[0] + 1
            meta[k, 5] = meta[k - 1, 5] + prol[k - 1].nnz

        def cat(parts, attr, dtype):
            return np.ascontiguousarray(np.concatenate([getattr(m, attr) for m in parts] or [np.zeros(0)]), dtype)

        self.meta = meta
        self.a_ptr, self.a_idx, self.a_dat = (cat(coarse_a, "indptr", INDEX), cat(coarse_a, "indices", INDEX),
                                              cat(coarse_a, "data", float))
        self.p_ptr, self.p_idx, self.p_dat = (cat(prol, "indptr", INDEX), cat(prol, "indices", INDEX),
                                              cat(prol, "data", float))
        total = int(sum(sizes))
        self.dinv = np.zeros(total)
        for k in range(1, nlev):
            self.dinv[meta[k, 1]:meta[k, 1] + sizes[k]] = 1.0 / coarse_a[k - 1].diagonal()
        self.cinv = np.ascontiguousarray(np.linalg.pinv(levels[-1].A.toarray()))
        self.vx = np.zeros(total)
        self.vb = np.zeros(total)
        self.levels = nlev

    def pcg(self, indptr, indices, data, b, x, rtol, maxiter, r, z, p, q):
        """Runs :func:`_pcg_amg` for the system (indptr, indices, data) with this hierarchy, in place on x."""
        if b.shape[0] != self.size:
            raise ValueError(f"hierarchy built for {self.size} unknowns, system has {b.shape[0]}")
        it, res = _pcg_amg(indptr, indices, data, b, x, rtol, maxiter, self.meta, self.a_ptr, self.a_idx,
                           self.a_dat, self.p_ptr, self.p_idx, self.p_dat, self.dinv, self.cinv, self.vx, self.vb,
                           r, z, p, q)
        return int(it), float(res)


AMG_MAX_ITERATIONS = 100  # beyond this the V-cycle is not doing its job: rebuild, then Jacobi


def solve_spd_amg(a: sp.csr_matrix, b: np.ndarray, x0: np.ndarray, rtol: float, maxiter: int,
                  hierarchy: AMGHierarchy | None = None):
    """CG preconditioned by one Ruge-Stuben AMG V-cycle (``hierarchy``, or one built afresh for ``a``).

    Same stopping rule as :func:`solve_spd` (||b - A x|| <= rtol ||b||, warm start from ``x0``);
    falls back to the Jacobi-PCG when pyamg is missing, the system is small, or the AMG-CG
    stalls. Returns (x, iterations, relative residual).
    """
    n = b.shape[0]
    if not AMG_AVAILABLE or n < AMG_MIN_UNKNOWNS:
        return solve_spd(a, b, x0, rtol, maxiter)
    h = hierarchy if hierarchy is not None else AMGHierarchy(a)
    x = np.array(x0, dtype=float, copy=True)
    work = [np.empty(n) for _ in range(4)]
    it, res = h.pcg(a.indptr.astype(INDEX), a.indices.astype(INDEX), a.data, np.asarray(b, float), x,
                    rtol, min(maxiter, AMG_MAX_ITERATIONS), *work)
    if not np.isfinite(res) or res > rtol:
        x2, it2, res2 = solve_spd(a, b, x if np.all(np.isfinite(x)) else x0, rtol, maxiter)
        return x2, it + it2, res2
    return x, it, res


@jit
def _pcg_jacobi(indptr, indices, data, b, x, rtol, maxiter, inv_diag, r, z, p, q):
    n = b.shape[0]
    _inverse_diagonal(indptr, indices, data, inv_diag)
    bnorm = np.sqrt(_dot(b, b))
    if bnorm == 0.0:
        for i in range(n):
            x[i] = 0.0
        return 0, 0.0
    _spmv(indptr, indices, data, x, q)
    rr = 0.0
    rz = 0.0
    for i in range(n):
        r[i] = b[i] - q[i]
        z[i] = inv_diag[i] * r[i]
        p[i] = z[i]
        rr += r[i] * r[i]
        rz += r[i] * z[i]
    res = np.sqrt(rr) / bnorm
    it = 0
    while res > rtol and it < maxiter:
        _spmv(indptr, indices, data, p, q)
        alpha = rz / _dot(p, q)
        rr = 0.0
        rz_new = 0.0
        for i in range(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * q[i]
            z[i] = inv_diag[i] * r[i]
            rr += r[i] * r[i]
            rz_new += r[i] * z[i]
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
        res = np.sqrt(rr) / bnorm
        it += 1
    return it, res


# serial like the CG: a parallel region costs more than these loops, and far more when another
# process holds one of the two cores
@jit
def _initial_guess(p, surface, x):
    for i in range(x.shape[0]):
        x[i] = 0.0 if surface[i] else p[i]


@jit
def _store_pressure(x, surface, p):
    for i in range(x.shape[0]):
        p[i] = 0.0 if surface[i] else max(x[i], 0.0)


def _grown(buf: np.ndarray, size: int) -> np.ndarray:
    """``buf`` if it holds ``size`` entries, else a new one with 25 % spare room."""
    return buf if buf.shape[0] >= size else np.empty(int(size * 1.25) + 16, buf.dtype)


class PressureSolver:
    """Pressure Poisson solves of one particle set, step after step.

    CSR and CG arrays keep spare capacity and grow only when the particle or pair count
    outgrows them. With ``use_amg`` and at least ``min_unknowns`` particles the CG is
    preconditioned by an AMG hierarchy that is rebuilt when the particle count changes, when a
    solve with it fails, or once the solves since its build have together needed
    ``rebuild_iterations`` CG iterations more than the fewest any of them took (an iteration
    count rule, so runs are reproducible; 0: rebuilt every step).
    Counters: ``solves``, ``builds``, ``iterations``.
    """

    def __init__(self, use_amg: bool = True, rebuild_iterations: int = 20, min_unknowns: int = AMG_MIN_UNKNOWNS):
        self.use_amg = bool(use_amg) and AMG_AVAILABLE
        self.rebuild_iterations = int(rebuild_iterations)
        self.min_unknowns = int(min_unknowns)
        self.indptr = np.zeros(1, INDEX)
        self.indices = np.zeros(0, INDEX)
        self.data = np.zeros(0)
        self.vectors = np.zeros((7, 0))  # b, x, r, z, p, q, inverse diagonal
        self.surface = np.zeros(0, bool)
        self.n = 0
        self.nnz = 0
        self.hierarchy: AMGHierarchy | None = None
        self.stale = True
        self.best_iterations = 0  # fewest CG iterations of a solve since the last build
        self.extra_iterations = 0  # iterations above that, summed over the solves since the build
        self.solves = 0
        self.builds = 0
        self.iterations = 0

    def assemble(self, nl, wl, surface, rho, coef, diag_extra, ghost_n0, surface_diag, ws) -> None:
        """A p = b with A_ii = c sum k_ij w_ij + diag_extra (+ p = 0 ghosts for missing neighbours when
        ``ghost_n0`` > 0), A_ij = -c k_ij w_ij, k_ij = 2/(rho_i + rho_j), over interior particles; a
        free-surface particle gets the row (surface_diag/rho_i + diag_extra) p_i = 0 (``surface_diag``
        only scales it like an interior diagonal). ``wl``: the pair weights of ``nl`` for re_lap
        (kernel.pair_weights)."""
        n = surface.shape[0]
        self.n = n
        self.surface = surface
        self.indptr = _grown(self.indptr, n + 1)
        if self.vectors.shape[1] < n:
            self.vectors = np.empty((7, int(n * 1.25) + 16))
        _pressure_row_pointers(nl.start, nl.nbr, wl, surface, self.indptr[:n + 1])
        self.nnz = int(self.indptr[n])
        if self.nnz >= INDEX_MAX:
            raise ValueError(f"pressure matrix with {self.nnz} entries exceeds the {INDEX.__name__} CSR index")
        self.indices = _grown(self.indices, self.nnz)
        self.data = _grown(self.data, self.nnz)
        _fill_pressure_rows(nl.start, nl.nbr, wl, surface, rho, coef, diag_extra, ghost_n0, surface_diag, ws,
                            self.indptr, self.indices, self.data)

    @property
    def rhs(self) -> np.ndarray:
        """Right-hand side buffer of the assembled system (fill it before :meth:`solve`)."""
        return self.vectors[0, :self.n]

    def matrix(self) -> sp.csr_matrix:
        """The assembled system as a scipy matrix (a copy)."""
        n, nnz = self.n, self.nnz
        return sp.csr_matrix((self.data[:nnz].copy(), self.indices[:nnz].copy(), self.indptr[:n + 1].copy()),
                             shape=(n, n))

    def solve(self, p: np.ndarray, rtol: float, maxiter: int) -> tuple[int, float]:
        """CG from ``p`` (0 on the free surface) to ||b - A x|| <= rtol ||b||; writes max(x, 0) (0 on the
        surface) into ``p``. Returns (iterations, relative residual)."""
        n, nnz = self.n, self.nnz
        ptr, idx, dat = self.indptr[:n + 1], self.indices[:nnz], self.data[:nnz]
        b, x, r, z, pv, q, d = (v[:n] for v in self.vectors)
        _initial_guess(p, self.surface, x)
        it, res = 0, np.inf
        if self.use_amg and n >= self.min_unknowns:
            for attempt in range(2):
                fresh = self.hierarchy is None or self.hierarchy.size != n or self.stale or attempt == 1
                if fresh:
                    self.hierarchy = AMGHierarchy(self.matrix())
                    self.builds += 1
                k, res = self.hierarchy.pcg(ptr, idx, dat, b, x, rtol, min(maxiter, AMG_MAX_ITERATIONS), r, z, pv, q)
                it += k
                if fresh:
                    self.best_iterations, self.extra_iterations = k, 0
                elif k < self.best_iterations:  # the first solve after a build may start from a poor guess
                    self.extra_iterations = max(self.extra_iterations - (self.best_iterations - k), 0)
                    self.best_iterations = k
                else:
                    self.extra_iterations += k - self.best_iterations
                # rebuild before the next solve once the drifting V-cycle has cost about a build's worth
                self.stale = self.extra_iterations >= self.rebuild_iterations
                if (np.isfinite(res) and res <= rtol) or fresh:
                    break
                if not np.all(np.isfinite(x)):
                    _initial_guess(p, self.surface, x)
        if not (np.isfinite(res) and res <= rtol):
            if not np.all(np.isfinite(x)):
                _initial_guess(p, self.surface, x)
            k, res = _pcg_jacobi(ptr, idx, dat, b, x, rtol, maxiter, d, r, z, pv, q)
            it += k
        _store_pressure(x, self.surface, p)
        self.solves += 1
        self.iterations += it
        return int(it), float(res)
