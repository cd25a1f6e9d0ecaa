"""MPS particle interaction models (Koshizuka & Oka 1996) with polygon-wall terms.

All kernels read the CSR neighbour list (``start, nbr, rx, ry, r``; r_ij = x_j - x_i)
and the per-particle wall sums ``ws`` (walls.wall_sums). Radii ``re_*`` are in
metres; d = 2. Virtual wall particles carry:
- number density: the tabulated wall weight Z(r_iw);
- gradient: p_w = p_i + rho_i g.(x_w - x_i) (hydrostatic extrapolation);
- divergence: wall velocity 0 (no penetration);
- velocity gradient / viscosity: no slip, virtual velocity extrapolated to 0 on the wall (walls.py).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dfpipe.dispatch import jit, particle_loop

from dfpipe.reservoir.kernel import weight
from dfpipe.reservoir.walls import (
    WS_GX,
    WS_GY,
    WS_MXX,
    WS_MXY,
    WS_MYY,
    WS_SX,
    WS_SY,
    WS_ZN,
    WS_ZV,
    behind_earlier_wall,
    virtual_particle,
)


@particle_loop(fastmath=False)
def number_density(start, w, ws, out):
    """n_i = sum_j w_ij + wall weight; ``w``: kernel.pair_weights of the list for re_n."""
    for i in prange(out.shape[0]):
        s = ws[i, WS_ZN]
        for k in range(start[i], start[i + 1]):
            s += w[k]
        out[i] = s


@particle_loop(fastmath=False)
def divergence(vel, start, nbr, rx, ry, r, wg, n0_g, ws, wall_vel_offset, out):
    """(d/n0) sum (u_j - u_i).r_ij w/r^2; the wall term uses u_i - wall_vel_offset (see solver.py).
    ``wg``: kernel.pair_weights for re_g (pairs of zero weight add nothing and are skipped)."""
    for i in prange(out.shape[0]):
        s = 0.0
        for k in range(start[i], start[i + 1]):
            if wg[k] > 0.0:
                j = nbr[k]
                s += ((vel[j, 0] - vel[i, 0]) * rx[k] + (vel[j, 1] - vel[i, 1]) * ry[k]) * wg[k] / (r[k] * r[k])
        s -= (vel[i, 0] - wall_vel_offset[0]) * ws[i, WS_GX] + (vel[i, 1] - wall_vel_offset[1]) * ws[i, WS_GY]
        out[i] = 2.0 / n0_g * s


@jit
def _wall_gradient_direct(i, pi, pmin, rhoi, gravity, wcount, wdist, wnx, wny, l0, re_g):
    """sum over virtual wall particles of (max(p_w, 0) - p_min) r_ij w/r^2, p_w hydrostatic from p_i;
    later contacts skip virtual particles behind earlier walls (corners count once)."""
    kmax = int(np.ceil(re_g / l0)) + 1
    gx = 0.0
    gy = 0.0
    for c in range(wcount[i]):
        d = max(wdist[i, c], 0.0)
        ax, ay = wnx[i, c], wny[i, c]
        for ix in range(-kmax, kmax + 1):
            for iy in range(0, kmax + 1):
                rx, ry = virtual_particle(ix, iy, d, ax, ay, l0)
                rr = np.sqrt(rx * rx + ry * ry)
                if rr >= re_g or behind_earlier_wall(i, c, rx, ry, wdist, wnx, wny):
                    continue
                pw = max(pi + rhoi * (gravity[0] * rx + gravity[1] * ry), 0.0)
                f = (pw - pmin) * weight(rr, re_g) / (rr * rr)
                gx += f * rx
                gy += f * ry
    return gx, gy


@particle_loop(fastmath=False)
def pressure_gradient(p, rho, gravity, start, nbr, rx, ry, r, wg, re_g, n0_g, ws, wcount, wdist, wnx, wny, l0, grad):
    """grad p with the minimum-pressure form (Koshizuka 1998) and hydrostatic wall pressure;
    ``wg``: kernel.pair_weights for re_g."""
    gnorm = max(np.sqrt(gravity[0] ** 2 + gravity[1] ** 2), 1e-12)
    for i in prange(p.shape[0]):
        pmin = p[i]
        for k in range(start[i], start[i + 1]):
            if r[k] < re_g and p[nbr[k]] < pmin:
                pmin = p[nbr[k]]
        gx = 0.0
        gy = 0.0
        for k in range(start[i], start[i + 1]):
            if wg[k] > 0.0:
                f = (p[nbr[k]] - pmin) * wg[k] / (r[k] * r[k])
                gx += f * rx[k]
                gy += f * ry[k]
        if wcount[i] > 0 and p[i] < rho[i] * gnorm * re_g:
            # near the free surface the extrapolated p_w turns negative on the upper virtual
            # particles and would pull particles onto the wall: sum them directly with p_w >= 0
            wx, wy = _wall_gradient_direct(i, p[i], pmin, rho[i], gravity, wcount, wdist, wnx, wny, l0, re_g)
            gx += wx
            gy += wy
        else:
            dp = p[i] - pmin
            gx += dp * ws[i, WS_GX] + rho[i] * (ws[i, WS_MXX] * gravity[0] + ws[i, WS_MXY] * gravity[1])
            gy += dp * ws[i, WS_GY] + rho[i] * (ws[i, WS_MXY] * gravity[0] + ws[i, WS_MYY] * gravity[1])
        grad[i, 0] = 2.0 / n0_g * gx
        grad[i, 1] = 2.0 / n0_g * gy


@particle_loop(fastmath=False)
def wall_load(p, vel, eta, wcount, wdist, wnx, wny, wgrp, group, table, inv_dx, l0, n0_g, lap_coef, load):
    """Force per unit width (N/m) each particle exerts on the walls of ``group``: pressure plus
    no-slip wall shear.

    Pressure: symmetric form (p_i + p_w) with p_w = p_i; on a lattice it integrates to the
    wall pressure exactly (sum over the particles = integral of p along the wall).
    Shear: the reaction to the wall term of the viscous Laplacian (the one in
    viscous_acceleration and the implicit matrix, per contact), lap_coef eta_i z_c u_t, with
    u_t the particle's velocity along the wall (the wall is at rest); ``vel`` is the velocity
    the viscous term was evaluated with.
    """
    for i in prange(p.shape[0]):
        lx = 0.0
        ly = 0.0
        for c in range(wcount[i]):
            if wgrp[i, c] == group:
                q = max(wdist[i, c], 0.0) / l0
                s = inv_dx * q
                k = min(int(s), table.shape[1] - 2)
                f = s - k
                g = ((1.0 - f) * table[3, k] + f * table[3, k + 1]) / l0
                a = 2.0 * p[i] * g * 2.0 / n0_g * l0 * l0
                nx, ny = wnx[i, c], wny[i, c]
                lx -= a * nx
                ly -= a * ny
                z = ((1.0 - f) * table[2, k] + f * table[2, k + 1]) / max(q, 0.25)
                un = vel[i, 0] * nx + vel[i, 1] * ny
                tau = lap_coef * eta[i] * z
                lx += tau * (vel[i, 0] - un * nx)
                ly += tau * (vel[i, 1] - un * ny)
        load[i, 0] = lx
        load[i, 1] = ly


@particle_loop(fastmath=False)
def shear_rate(vel, start, nbr, rx, ry, r, wg, n0_g, ws, out):
    """gammadot = sqrt(2 D:D), D = sym(grad u), grad u from the MPS gradient model (no-slip walls);
    ``wg``: kernel.pair_weights for re_g."""
    for i in prange(out.shape[0]):
        a = 0.0  # du/dx
        b = 0.0  # du/dy
        c = 0.0  # dv/dx
        d = 0.0  # dv/dy
        for k in range(start[i], start[i + 1]):
            if wg[k] > 0.0:
                j = nbr[k]
                f = wg[k] / (r[k] * r[k])
                du = vel[j, 0] - vel[i, 0]
                dv = vel[j, 1] - vel[i, 1]
                a += du * rx[k] * f
                b += du * ry[k] * f
                c += dv * rx[k] * f
                d += dv * ry[k] * f
        a += vel[i, 0] * ws[i, WS_SX]
        b += vel[i, 0] * ws[i, WS_SY]
        c += vel[i, 1] * ws[i, WS_SX]
        d += vel[i, 1] * ws[i, WS_SY]
        s = 2.0 / n0_g
        d12 = 0.5 * s * (b + c)
        out[i] = np.sqrt(2.0 * ((s * a) ** 2 + (s * d) ** 2 + 2.0 * d12 * d12))


@particle_loop(fastmath=False)
def laplacian(phi, start, nbr, r, re_lap, coef, out):
    """(2d/(lambda n0)) sum (phi_j - phi_i) w, no wall term (operator tests)."""
    for i in prange(out.shape[0]):
        s = 0.0
        for k in range(start[i], start[i + 1]):
            s += (phi[nbr[k]] - phi[i]) * weight(r[k], re_lap)
        out[i] = coef * s


@particle_loop(fastmath=False)
def plain_gradient(phi, start, nbr, rx, ry, r, re_g, n0_g, out):
    """(d/n0) sum (phi_j - phi_i) r_ij w/r^2 (operator tests)."""
    for i in prange(out.shape[0]):
        gx = 0.0
        gy = 0.0
        for k in range(start[i], start[i + 1]):
            if r[k] < re_g:
                f = (phi[nbr[k]] - phi[i]) * weight(r[k], re_g) / (r[k] * r[k])
                gx += f * rx[k]
                gy += f * ry[k]
        out[i, 0] = 2.0 / n0_g * gx
        out[i, 1] = 2.0 / n0_g * gy


@particle_loop(fastmath=False)
def viscous_acceleration(vel, eta, rho, start, nbr, wl, coef, ws, acc):
    """Explicit viscous acceleration, harmonic-mean pair viscosity, no-slip walls; ``wl``:
    kernel.pair_weights for re_lap."""
    for i in prange(vel.shape[0]):
        ax = 0.0
        ay = 0.0
        for k in range(start[i], start[i + 1]):
            w = wl[k]
            if w > 0.0:
                j = nbr[k]
                e = 2.0 * eta[i] * eta[j] / (eta[i] + eta[j])
                ax += e * (vel[j, 0] - vel[i, 0]) * w
                ay += e * (vel[j, 1] - vel[i, 1]) * w
        z = ws[i, WS_ZV]
        acc[i, 0] = coef * (ax - eta[i] * z * vel[i, 0]) / rho[i]
        acc[i, 1] = coef * (ay - eta[i] * z * vel[i, 1]) / rho[i]


@jit
def particle_shift(start, nbr, rx, ry, r, re_g, n0_g, ws, surface, coef, max_shift, shift):
    """Particle shifting (Lind et al. 2012, in the MPS gradient form; free-surface treatment after
    Lind et al. 2012 and Khayyer et al. 2017): ``shift_i = -coef grad C_i`` with the particle
    concentration gradient ``grad C_i = (d/n0) sum_j r_ij w_ij/r_ij^2`` plus the virtual wall
    lattice (``ws``), which vanishes on a full lattice and points towards crowded neighbours.

    A particle on the free surface or with a free-surface neighbour is shifted only along the
    surface: the component along its own grad C (the surface normal) is removed, so shifting
    never moves the surface itself. The shift is capped at ``max_shift`` (m).
    Returns the number of capped shifts."""
    capped = 0
    for i in range(shift.shape[0]):
        gx = ws[i, WS_GX]
        gy = ws[i, WS_GY]
        near = surface[i]
        for k in range(start[i], start[i + 1]):
            if r[k] < re_g:
                f = weight(r[k], re_g) / (r[k] * r[k])
                gx += f * rx[k]
                gy += f * ry[k]
                if surface[nbr[k]]:
                    near = True
        gx *= 2.0 / n0_g
        gy *= 2.0 / n0_g
        sx = -coef * gx
        sy = -coef * gy
        if near:
            g2 = gx * gx + gy * gy
            if g2 > 0.0:
                d = (sx * gx + sy * gy) / g2
                sx -= d * gx
                sy -= d * gy
            else:
                sx = 0.0
                sy = 0.0
        s = np.sqrt(sx * sx + sy * sy)
        if s > max_shift:
            sx *= max_shift / s
            sy *= max_shift / s
            capped += 1
        shift[i, 0] = sx
        shift[i, 1] = sy
    return capped


@particle_loop(fastmath=False)
def near_surface(start, nbr, r, re, surface, out):
    """out_i: particle i is on the free surface or has a free-surface neighbour within ``re``."""
    for i in prange(out.shape[0]):
        hit = surface[i]
        if not hit:
            for k in range(start[i], start[i + 1]):
                if r[k] < re and surface[nbr[k]]:
                    hit = True
                    break
        out[i] = hit


@particle_loop(fastmath=False)
def corrected_gradient(p, rho, gravity, start, nbr, rx, ry, r, re_g, n0_g, ws, min_det, grad):
    """grad p_i = M_i^-1 sum_j (p_j - p_i) r_ij w/r^2 + (2/n0) (p_i - p^_i) (sum_j r_ij w/r^2 + walls).

    The first term has the corrective matrix M_i = sum_j w r_ij r_ij^T / r^2 (+ the wall lattice's
    moments; Khayyer & Gotoh 2011), exact for a linear pressure on any stencil, so a particle on or
    next to the free surface is held up by exactly rho g (the plain MPS gradient gives the surface
    layer of a lattice 0.50 rho g). Walls: hydrostatic p_w, whose sum is rho_i M_w g. The second
    term keeps the repulsion of Koshizuka's minimum-pressure form, with p^_i the least of
    p_j - rho_i g.r_ij over the neighbours (and p_i): zero for a hydrostatic pressure on any
    stencil, positive where a neighbour is pressed closer than hydrostatics allows. A particle with
    det(2 M_i / n0) < ``min_det`` (too few neighbours to invert M) keeps the plain gradient."""
    scale = 2.0 / n0_g
    for i in prange(p.shape[0]):
        mxx = ws[i, WS_MXX]
        mxy = ws[i, WS_MXY]
        myy = ws[i, WS_MYY]
        gx = rho[i] * (mxx * gravity[0] + mxy * gravity[1])
        gy = rho[i] * (mxy * gravity[0] + myy * gravity[1])
        sx = ws[i, WS_GX]
        sy = ws[i, WS_GY]
        p_hat = p[i]
        for k in range(start[i], start[i + 1]):
            if r[k] < re_g:
                j = nbr[k]
                w = weight(r[k], re_g) / (r[k] * r[k])
                f = (p[j] - p[i]) * w
                gx += f * rx[k]
                gy += f * ry[k]
                sx += w * rx[k]
                sy += w * ry[k]
                mxx += w * rx[k] * rx[k]
                mxy += w * rx[k] * ry[k]
                myy += w * ry[k] * ry[k]
                q = p[j] - rho[i] * (gravity[0] * rx[k] + gravity[1] * ry[k])
                if q < p_hat:
                    p_hat = q
        det = mxx * myy - mxy * mxy
        if det * scale * scale < min_det:
            continue
        grad[i, 0] = (myy * gx - mxy * gy) / det + scale * (p[i] - p_hat) * sx
        grad[i, 1] = (mxx * gy - mxy * gx) / det + scale * (p[i] - p_hat) * sy



@particle_loop(fastmath=False)
def sparse_surface(start, r, re, min_neighbours, surface):
    """Adds to ``surface`` the particles with fewer than ``min_neighbours`` fluid neighbours inside
    ``re``, which the number-density test n < beta n0 misses next to a wall: there the virtual wall
    lattice supplies about half of n0, and one close neighbour (w = 3.2 at 0.5 l0 for re = 2.1 l0)
    the rest, so a two-particle droplet sliding on a wall counts as interior and its PPE row turns
    the pair's relative motion into pressures of 10-100 MPa (docs/reservoir.md, Splash)."""
    for i in prange(surface.shape[0]):
        if surface[i]:
            continue
        count = 0
        for k in range(start[i], start[i + 1]):
            if r[k] < re:
                count += 1
        if count < min_neighbours:
            surface[i] = True


@jit(inline="always")
def _root(parent, i):
    """Root of i in the union-find forest ``parent`` (with path halving)."""
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@jit
def isolated_clusters_to_surface(start, nbr, w, surface, parent, touches, anchored):
    """Adds to ``surface`` every particle of an interior cluster with no free-surface neighbour.

    Clusters are the connected components of the interior particles under the pairs of nonzero
    weight ``w`` (the PPE's couplings). A cluster that touches no free-surface particle has a
    Neumann-only PPE block: nothing fixes its pressure level but the quasi-compressibility alpha/dt^2
    on the diagonal (0.0072 of a diagonal of 0.66 for a pair at l0 0.04 m), so a small positive source
    becomes a pressure of 1e7 Pa (docs/reservoir.md, Splash). Such clusters are droplets pressed on
    a wall, where the wall lattice lifts n to n0. ``parent``, ``touches``, ``anchored``: work arrays
    of the particle count. Returns the number of particles added. (A domain with no free surface at
    all would be turned to free surface entirely: the reservoir scenes always have one.)"""
    n = surface.shape[0]
    for i in range(n):
        parent[i] = i
        touches[i] = False
        anchored[i] = False
    for i in range(n):
        if surface[i]:
            continue
        for q in range(start[i], start[i + 1]):
            if w[q] <= 0.0:
                continue
            j = nbr[q]
            if surface[j]:
                touches[i] = True
            elif j > i:  # the list holds both directions of a pair
                ri = _root(parent, i)
                rj = _root(parent, j)
                if ri != rj:
                    parent[max(ri, rj)] = min(ri, rj)
    for i in range(n):
        if touches[i]:
            anchored[_root(parent, i)] = True
    added = 0
    for i in range(n):
        if not surface[i] and not anchored[_root(parent, i)]:
            surface[i] = True
            added += 1
    return added
