"""SPH kernel, cell list and the two neighbour passes (depth, forces).

Particles live in the horizontal plane; ``V`` is a particle's volume, ``d`` the
vertical flow depth (volume per horizontal area) from the SPH summation, ``ell``
the smoothing length (kernel support 2 ell). The arrays are kept in cell order
(re-sorted every step) so that neighbours are contiguous in memory: the
neighbour loops then run from cache (runout-swsph notes, section 9).
"""

from __future__ import annotations

import math

import numba as nb

from dfpipe.runout.dispatch import particle_loop

W_NORM = 7.0 / (4.0 * math.pi)  # 2-D Wendland C2 with support 2 ell


@nb.njit(inline="always", fastmath=True)
def kernel(r, ell):
    q = r / ell
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return W_NORM / (ell * ell) * t2 * t2 * (2.0 * q + 1.0)


@nb.njit(inline="always", fastmath=True)
def kernel_dr(r, ell):
    """dW/dr."""
    q = r / ell
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * W_NORM / (ell * ell * ell) * q * t * t * t


# ---------------------------------------------------------------- cell list
@nb.njit(cache=True)
def cell_sort(x, y, n, keep, xmin, ymin, cs, ncx, ncy, start, cid, order):
    """Counting sort of the kept particles by cell; returns the number kept.

    ``start`` (>= ncx*ncy+1) gets the first index of each cell in the new order,
    ``order[k]`` the old index of the particle that goes to place k.
    """
    nc = ncx * ncy
    for c in range(nc + 1):
        start[c] = 0
    for i in range(n):
        if keep[i]:
            cx = min(int((x[i] - xmin) / cs), ncx - 1)
            cy = min(int((y[i] - ymin) / cs), ncy - 1)
            c = cy * ncx + cx
            cid[i] = c
            start[c + 1] += 1
        else:
            cid[i] = -1
    for c in range(nc):
        start[c + 1] += start[c]
    fill = start[:nc].copy()  # one small array per sort (cells, not particles)
    for i in range(n):
        c = cid[i]
        if c >= 0:
            order[fill[c]] = i
            fill[c] += 1
    return start[nc]


@particle_loop(fastmath=False)
def gather(src, dst, order, m):
    """dst[:, k] = src[:, order[k]] for k < m (all particle fields at once)."""
    nf = src.shape[0]
    for k in nb.prange(m):
        o = order[k]
        for f in range(nf):
            dst[f, k] = src[f, o]


# ---------------------------------------------------------------- depth pass
@particle_loop()
def depth_newton(x, y, vol, d, ell, n, eta, ell_cap, xmin, ymin, cs, ncx, ncy, start, resid, omega):
    """One Newton step on R(d) = d - sum_j V_j W(r_ij, ell_i(d)), ell_i = eta sqrt(V_i / d_i).

    The smoothing length follows the particle's *current* volume (so it stays right
    when entrainment adds volume). Updates d and ell in place; resid gets |R|/d and
    omega the grad-h factor Omega = -sum V r dW/dr / (2 d) (1 for a uniform layer,
    1 where ell is capped and so does not follow d).
    """
    for i in nb.prange(n):
        xi = x[i]
        yi = y[i]
        di = d[i]
        li = min(eta * math.sqrt(vol[i] / di), ell_cap)
        capped = li >= ell_cap
        s = 0.0
        s2 = 0.0
        cx = min(int((xi - xmin) / cs), ncx - 1)
        cy = min(int((yi - ymin) / cs), ncy - 1)
        sup2 = 4.0 * li * li
        for gy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            j0 = start[gy * ncx + max(cx - 1, 0)]
            j1 = start[gy * ncx + min(cx + 1, ncx - 1) + 1]
            for j in range(j0, j1):
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                if r2 < sup2:
                    r = math.sqrt(r2)
                    w = kernel(r, li)
                    s += vol[j] * w
                    s2 += vol[j] * (2.0 * w + r * kernel_dr(r, li))
        res = di - s
        dres = 1.0 if capped else 1.0 - s2 / (2.0 * di)
        if dres > 0.2:
            dn = di - res / dres
        else:
            dn = s  # fixed point where Newton's slope is unreliable
        dn = min(max(dn, 0.5 * di), 2.0 * di)
        resid[i] = abs(res) / di
        # bounded: right after a split the iteration is not converged and Omega can be far off
        omega[i] = 1.0 if capped else min(max((2.0 * s - s2) / (2.0 * di), 0.5), 2.0)
        d[i] = dn
        ell[i] = min(eta * math.sqrt(vol[i] / dn), ell_cap)


# ---------------------------------------------------------------- force pass
@particle_loop()
def forces(x, y, ux, uy, vol, d, ell, pc, omega, snd, n, alpha, xmin, ymin, cs, ncx, ncy, start,
           fx, fy, div, sxx, syy, sxy):
    """Horizontal pressure + viscosity force per unit mass, and velocity divergence.

    f_i = -sum_j V_j [ pc_i/(2 Omega_i) grad W(ell_i) + pc_j/(2 Omega_j) grad W(ell_j) + Pi_ij grad W_mean ],
    the variational form with variable smoothing length (Vacondio et al. 2012; pairwise
    antisymmetric, so momentum conserving).
    pc = k g_n cos(theta) turns the horizontal depth gradient into the Savage-Hutter
    pressure gradient k g cos(theta) grad h; Pi is Monaghan's artificial viscosity
    (only between approaching particles), with sound speed snd = sqrt(k g_n h).
    Also the strain rate (sxx, syy, sxy; its trace is div) for splitting along the stretch.
    """
    for i in nb.prange(n):
        xi = x[i]
        yi = y[i]
        li = ell[i]
        uxi = ux[i]
        uyi = uy[i]
        ax = 0.0
        ay = 0.0
        lxx = 0.0
        lyy = 0.0
        lxy = 0.0
        cx = min(int((xi - xmin) / cs), ncx - 1)
        cy = min(int((yi - ymin) / cs), ncy - 1)
        for gy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            j0 = start[gy * ncx + max(cx - 1, 0)]
            j1 = start[gy * ncx + min(cx + 1, ncx - 1) + 1]
            for j in range(j0, j1):
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                lj = ell[j]
                lm = max(li, lj)
                if r2 >= 4.0 * lm * lm or r2 < 1e-24:
                    continue
                r = math.sqrt(r2)
                dwi = kernel_dr(r, li)
                dwj = kernel_dr(r, lj)
                dw = 0.5 * (dwi + dwj) / r
                press = 0.5 * (pc[i] / omega[i] * dwi + pc[j] / omega[j] * dwj) / r
                coef = 0.0
                dux = uxi - ux[j]
                duy = uyi - uy[j]
                vdr = dux * dx + duy * dy
                if vdr < 0.0:
                    lbar = 0.5 * (li + lj)
                    mu = lbar * vdr / (r2 + 0.01 * lbar * lbar)
                    coef -= alpha * 0.5 * (snd[i] + snd[j]) * mu / (0.5 * (d[i] + d[j]))
                ax -= vol[j] * (press + coef * dw) * dx
                ay -= vol[j] * (press + coef * dw) * dy
                g = vol[j] * dwi / r
                lxx -= g * dux * dx
                lyy -= g * duy * dy
                lxy -= 0.5 * g * (dux * dy + duy * dx)
        fx[i] = ax
        fy[i] = ay
        div[i] = (lxx + lyy) / d[i]
        sxx[i] = lxx / d[i]
        syy[i] = lyy / d[i]
        sxy[i] = lxy / d[i]
