"""numba kernels of the discrete-element engine: cell list, contact forces, velocity Verlet.

Everything here takes arrays and named records and allocates nothing per step; the driver
(``engine.Simulation``) owns the state. Conventions:

- x, v, w (spin), f, t (torque), fext, text: (n, 3) float64; rad, mass, inertia, invm, invi: (n,);
  a fixed particle has invm = invi = 0 (it keeps its velocity: zero, or a prescribed one, and no spin).
- Box: per axis a periodic flag and length; a periodic axis keeps positions in [0, L).
- Contact history: pair (i, j), i < j, lives in one of i's K slots (the force pass meets each pair
  once, from whichever of the two cells is "ahead", and evaluates it in the order i < j): hist_j[i, s] = j (-1: free),
  hist_xi[i, s] the tangential spring (m), hist_mr[i, s] the rolling spring torque (N m), hist_seen
  the step it was last touched (slots not touched in a step are freed after the force pass).
  Wall contacts: wall_xi[i, w], wall_mr[i, w], zeroed when the contact opens.
- diag (float64, len >= 8): [0] elastic energy (J), [1] contacts, [2] slot overflow (count),
  [3] largest overlap / smaller radius, [4] recorded contacts, [5] non-finite flag.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb

from dfpipe.dispatch import jit

# periodic flags (0/1) and lengths (m) of the three axes; a non-periodic axis' length is unused
Box = namedtuple("Box", "px py pz lx ly lz")

# diag slots
D_ELASTIC, D_CONTACTS, D_OVERFLOW, D_OVERLAP, D_RECORDED, D_NONFINITE = range(6)
N_DIAG = 8
# the grid record written by build_cells: lo (3), cs (3), nc (3)
N_GRID = 9
# fast-math flags of the force pass: no nnan/ninf, so non-finite values still propagate to the check
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}


@nb.njit(inline="always")
def _axis(lo_v, hi_v, periodic, length, cut):
    """(lo, cell size, cells) of one axis."""
    if periodic:
        nc = max(int(length / cut), 1)
        return 0.0, length / nc, nc
    ext = hi_v - lo_v
    nc = max(int(ext / cut), 1)
    cs = max(ext / nc, cut)
    return lo_v, cs, nc


@jit
def build_cells(x, n, box, cut, cap, grid, start, items, cid):
    """Counting sort of the particles into cells of side >= cut. ``start`` has >= cap + 1 entries;
    the non-periodic axes take the particles' extent (with fewer, larger cells if the grid would
    exceed cap). Writes lo, cs, nc into ``grid``."""
    # extents (scalars: no allocation per step)
    xl = yl = zl = 1e300
    xh = yh = zh = -1e300
    for i in range(n):
        xl = min(xl, x[i, 0])
        xh = max(xh, x[i, 0])
        yl = min(yl, x[i, 1])
        yh = max(yh, x[i, 1])
        zl = min(zl, x[i, 2])
        zh = max(zh, x[i, 2])
    l0, cs, nc = _axis(xl - 1e-9, xh + 1e-9, box.px, box.lx, cut)
    grid[0], grid[3], grid[6] = l0, cs, nc
    l0, cs, nc = _axis(yl - 1e-9, yh + 1e-9, box.py, box.ly, cut)
    grid[1], grid[4], grid[7] = l0, cs, nc
    l0, cs, nc = _axis(zl - 1e-9, zh + 1e-9, box.pz, box.lz, cut)
    grid[2], grid[5], grid[8] = l0, cs, nc
    tot = int(grid[6]) * int(grid[7]) * int(grid[8])
    if tot > cap:  # shrink the non-periodic axes (a particle far away); periodic ones keep their cells
        for d in range(3):
            per = box.px if d == 0 else (box.py if d == 1 else box.pz)
            if not per and tot > cap:
                other = tot // int(grid[6 + d])
                nc = max(cap // other, 1)
                grid[3 + d] = grid[3 + d] * grid[6 + d] / nc
                grid[6 + d] = nc
                tot = other * nc
    ncx, ncy, ncz = int(grid[6]), int(grid[7]), int(grid[8])
    nct = ncx * ncy * ncz
    for c in range(nct + 1):
        start[c] = 0
    for i in range(n):
        cx = min(max(int((x[i, 0] - grid[0]) / grid[3]), 0), ncx - 1)
        cy = min(max(int((x[i, 1] - grid[1]) / grid[4]), 0), ncy - 1)
        cz = min(max(int((x[i, 2] - grid[2]) / grid[5]), 0), ncz - 1)
        c = (cy * ncz + cz) * ncx + cx
        cid[i] = c
        start[c + 1] += 1
    for c in range(nct):
        start[c + 1] += start[c]
    # place, advancing start[c] to the end of cell c, then shift back
    for i in range(n):
        c = cid[i]
        items[start[c]] = i
        start[c] += 1
    for c in range(nct, 0, -1):
        start[c] = start[c - 1]
    start[0] = 0
    return nct


@nb.njit(inline="always")
def _rotate_into_plane(h, n0, n1, n2):
    """Project the history vector h onto the plane normal to n, keeping its length."""
    old = math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
    if old == 0.0:
        return
    p = h[0] * n0 + h[1] * n1 + h[2] * n2
    h[0] -= p * n0
    h[1] -= p * n1
    h[2] -= p * n2
    new = math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
    if new > 0.0:
        s = old / new
        h[0] *= s
        h[1] *= s
        h[2] *= s


@nb.njit(inline="always")
def _contact(i, j, n0, n1, n2, delta, ai, aj, mstar, irr, mu, mur, x, v, w, f, t, xi, mr, law, dt, diag,
             rec, rb0, rb1, rb2):
    """Forces of one open contact on i (and -F on j >= 0; j < 0: a wall). n points from j to i.
    xi, mr: the contact's tangential and rolling springs (updated). rb: branch vector written to
    ``rec`` when rec is non-empty (contact stress). Returns nothing; adds to f, t and diag."""
    kn, kt = law.kn, law.kt
    # relative velocity of i's contact point against j's: v_i - v_j - (a_i w_i + a_j w_j) x n
    if j >= 0:
        c0 = ai * w[i, 0] + aj * w[j, 0]
        c1 = ai * w[i, 1] + aj * w[j, 1]
        c2 = ai * w[i, 2] + aj * w[j, 2]
        vr0 = v[i, 0] - v[j, 0] - (c1 * n2 - c2 * n1)
        vr1 = v[i, 1] - v[j, 1] - (c2 * n0 - c0 * n2)
        vr2 = v[i, 2] - v[j, 2] - (c0 * n1 - c1 * n0)
        wr0 = w[i, 0] - w[j, 0]
        wr1 = w[i, 1] - w[j, 1]
        wr2 = w[i, 2] - w[j, 2]
    else:
        c0 = ai * w[i, 0]
        c1 = ai * w[i, 1]
        c2 = ai * w[i, 2]
        vr0 = v[i, 0] - (c1 * n2 - c2 * n1)
        vr1 = v[i, 1] - (c2 * n0 - c0 * n2)
        vr2 = v[i, 2] - (c0 * n1 - c1 * n0)
        wr0 = w[i, 0]
        wr1 = w[i, 1]
        wr2 = w[i, 2]
    vn = vr0 * n0 + vr1 * n1 + vr2 * n2
    vt0 = vr0 - vn * n0
    vt1 = vr1 - vn * n1
    vt2 = vr2 - vn * n2
    fn = kn * delta - 2.0 * law.zn * math.sqrt(mstar * kn) * vn  # along n, on i
    fnc = max(fn, 0.0)
    # Cundall-Strack tangential spring
    _rotate_into_plane(xi, n0, n1, n2)
    xi[0] += vt0 * dt
    xi[1] += vt1 * dt
    xi[2] += vt2 * dt
    gt = 2.0 * law.zt * math.sqrt(mstar * kt)
    ft0 = -kt * xi[0] - gt * vt0
    ft1 = -kt * xi[1] - gt * vt1
    ft2 = -kt * xi[2] - gt * vt2
    ftm = math.sqrt(ft0 * ft0 + ft1 * ft1 + ft2 * ft2)
    fmax = mu * fnc
    if ftm > fmax:  # sliding: force at the Coulomb limit, spring stretched to carry it alone
        s = fmax / ftm if ftm > 0.0 else 0.0
        ft0 *= s
        ft1 *= s
        ft2 *= s
        xi[0] = -ft0 / kt
        xi[1] = -ft1 / kt
        xi[2] = -ft2 / kt
    fx = fn * n0 + ft0
    fy = fn * n1 + ft1
    fz = fn * n2 + ft2
    # torques of the tangential force: -a_i n x Ft on i, -a_j n x Ft on j
    q0 = n1 * ft2 - n2 * ft1
    q1 = n2 * ft0 - n0 * ft2
    q2 = n0 * ft1 - n1 * ft0
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    elastic = 0.5 * kn * delta * delta + 0.5 * kt * (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2])
    if mur > 0.0:
        # rolling: Ai et al. (2011) type C, on the tangential part of the relative spin
        reff = ai * aj / (ai + aj) if j >= 0 else ai
        kr = 2.25 * kn * mur * mur * reff * reff
        p = wr0 * n0 + wr1 * n1 + wr2 * n2
        wr0 -= p * n0
        wr1 -= p * n1
        wr2 -= p * n2
        _rotate_into_plane(mr, n0, n1, n2)
        mr[0] -= kr * wr0 * dt
        mr[1] -= kr * wr1 * dt
        mr[2] -= kr * wr2 * dt
        mm = math.sqrt(mr[0] * mr[0] + mr[1] * mr[1] + mr[2] * mr[2])
        mlim = mur * reff * fnc
        if mm > mlim:  # full mobilisation: limit torque, no viscous part
            s = mlim / mm if mm > 0.0 else 0.0
            mr[0] *= s
            mr[1] *= s
            mr[2] *= s
            m0, m1, m2 = mr[0], mr[1], mr[2]
        else:
            cr = law.zr * 2.0 * math.sqrt(irr * kr)
            m0 = mr[0] - cr * wr0
            m1 = mr[1] - cr * wr1
            m2 = mr[2] - cr * wr2
        elastic += 0.5 * (mr[0] * mr[0] + mr[1] * mr[1] + mr[2] * mr[2]) / kr
    f[i, 0] += fx
    f[i, 1] += fy
    f[i, 2] += fz
    t[i, 0] += -ai * q0 + m0
    t[i, 1] += -ai * q1 + m1
    t[i, 2] += -ai * q2 + m2
    if j >= 0:
        f[j, 0] -= fx
        f[j, 1] -= fy
        f[j, 2] -= fz
        t[j, 0] += -aj * q0 - m0
        t[j, 1] += -aj * q1 - m1
        t[j, 2] += -aj * q2 - m2
    diag[D_ELASTIC] += elastic
    diag[D_CONTACTS] += 1.0
    ov = delta / (min(ai, aj) if j >= 0 else ai)
    if ov > diag[D_OVERLAP]:
        diag[D_OVERLAP] = ov
    if rec.shape[0] > 0:
        k = int(diag[D_RECORDED])
        if k < rec.shape[0]:
            rec[k, 0] = i
            rec[k, 1] = j
            rec[k, 2] = fx
            rec[k, 3] = fy
            rec[k, 4] = fz
            rec[k, 5] = rb0
            rec[k, 6] = rb1
            rec[k, 7] = rb2
            diag[D_RECORDED] += 1.0


@jit(fastmath=FAST)
def forces(x, v, w, f, t, fext, text, rad, mass, inertia, invm, gravity, n, box, law, dt, grid, start, items, cid,
           hist_j, hist_xi, hist_mr, hist_seen, stamp, wall_p, wall_n, wall_xi, wall_mr, diag, rec):
    """Contact, gravity and external forces and torques at the current positions and velocities."""
    diag[D_ELASTIC] = 0.0
    diag[D_CONTACTS] = 0.0
    diag[D_RECORDED] = 0.0
    for i in range(n):
        if invm[i] > 0.0:
            f[i, 0] = mass[i] * gravity[0] + fext[i, 0]
            f[i, 1] = mass[i] * gravity[1] + fext[i, 1]
            f[i, 2] = mass[i] * gravity[2] + fext[i, 2]
        else:
            f[i, 0] = fext[i, 0]
            f[i, 1] = fext[i, 1]
            f[i, 2] = fext[i, 2]
        t[i, 0] = text[i, 0]
        t[i, 1] = text[i, 1]
        t[i, 2] = text[i, 2]
    lox, loy, loz = grid[0], grid[1], grid[2]
    csx, csy, csz = grid[3], grid[4], grid[5]
    ncx, ncy, ncz = int(grid[6]), int(grid[7]), int(grid[8])
    K = hist_j.shape[1]
    nw = wall_p.shape[0]
    for i in range(n):
        ai = rad[i]
        c = cid[i]
        cx = c % ncx
        cz = (c // ncx) % ncz
        cy = c // (ncx * ncz)
        # half shell: the own cell (j > i) and the 13 cells of offsets after (0, 0, 0) in (y, z, x)
        # order; with >= 3 cells on a periodic axis each pair of cells is met once
        for oy in range(0, 2):
            gy = cy + oy
            if box.py:
                gy = gy % ncy
            elif gy >= ncy:
                continue
            for oz in range(-1 if oy else 0, 2):
                gz = cz + oz
                if box.pz:
                    gz = (gz + ncz) % ncz
                elif gz < 0 or gz >= ncz:
                    continue
                for ox in range(-1 if (oy or oz) else 0, 2):
                    gx = cx + ox
                    if box.px:
                        gx = (gx + ncx) % ncx
                    elif gx < 0 or gx >= ncx:
                        continue
                    own = oy == 0 and oz == 0 and ox == 0
                    c = (gy * ncz + gz) * ncx + gx
                    for k in range(start[c], start[c + 1]):
                        j = items[k]
                        if own and j <= i:
                            continue
                        if invm[i] == 0.0 and invm[j] == 0.0:
                            continue
                        d0 = x[i, 0] - x[j, 0]
                        d1 = x[i, 1] - x[j, 1]
                        d2 = x[i, 2] - x[j, 2]
                        if box.px:
                            d0 -= box.lx * math.floor(d0 / box.lx + 0.5)
                        if box.py:
                            d1 -= box.ly * math.floor(d1 / box.ly + 0.5)
                        if box.pz:
                            d2 -= box.lz * math.floor(d2 / box.lz + 0.5)
                        aj = rad[j]
                        s = ai + aj
                        r2 = d0 * d0 + d1 * d1 + d2 * d2
                        if r2 >= s * s or r2 == 0.0:
                            continue
                        r = math.sqrt(r2)
                        # the pair's history slot, in the lower index's slots (p owns, o the other)
                        p_, o_ = (i, j) if i < j else (j, i)
                        slot = -1
                        free = -1
                        for q in range(K):
                            hj = hist_j[p_, q]
                            if hj == o_:
                                slot = q
                                break
                            if hj < 0 and free < 0:
                                free = q
                        if slot < 0:
                            if free < 0:
                                diag[D_OVERFLOW] += 1.0
                                continue
                            slot = free
                            hist_j[p_, slot] = o_
                            for dd in range(3):
                                hist_xi[p_, slot, dd] = 0.0
                                hist_mr[p_, slot, dd] = 0.0
                        hist_seen[p_, slot] = stamp
                        mstar = 1.0 / (invm[i] + invm[j])
                        ii = inertia[i] + mass[i] * ai * ai if invm[i] > 0.0 else 0.0
                        ij = inertia[j] + mass[j] * aj * aj if invm[j] > 0.0 else 0.0
                        irr = ii * ij / (ii + ij) if ii > 0.0 and ij > 0.0 else ii + ij
                        # canonical order (lower index first): the springs are i's displacement against j
                        sg = 1.0 if i < j else -1.0
                        _contact(p_, o_, sg * d0 / r, sg * d1 / r, sg * d2 / r, s - r, rad[p_], rad[o_], mstar, irr,
                                 law.mu, law.mur, x, v, w, f, t, hist_xi[p_, slot], hist_mr[p_, slot], law, dt, diag,
                                 rec, sg * d0, sg * d1, sg * d2)
        # walls
        if invm[i] > 0.0:
            for q in range(nw):
                n0, n1, n2 = wall_n[q, 0], wall_n[q, 1], wall_n[q, 2]
                dist = ((x[i, 0] - wall_p[q, 0]) * n0 + (x[i, 1] - wall_p[q, 1]) * n1
                        + (x[i, 2] - wall_p[q, 2]) * n2)
                if dist >= ai:
                    for dd in range(3):
                        wall_xi[i, q, dd] = 0.0
                        wall_mr[i, q, dd] = 0.0
                    continue
                irr = inertia[i] + mass[i] * ai * ai
                _contact(i, -1 - q, n0, n1, n2, ai - dist, ai, ai, mass[i], irr, law.mu_w, law.mur_w, x, v, w, f,
                         t, wall_xi[i, q], wall_mr[i, q], law, dt, diag, rec, dist * n0, dist * n1, dist * n2)
    # free the slots of contacts that opened
    for i in range(n):
        for q in range(K):
            if hist_j[i, q] >= 0 and hist_seen[i, q] != stamp:
                hist_j[i, q] = -1


@jit
def kick(v, w, f, t, invm, invi, n, h):
    """v += h f / m, w += h t / I (free particles)."""
    for i in range(n):
        if invm[i] > 0.0:
            for d in range(3):
                v[i, d] += h * f[i, d] * invm[i]
                w[i, d] += h * t[i, d] * invi[i]


@jit
def predict(v, w, f, t, invm, invi, n, h, vp, wp):
    """vp = v + h f / m, wp = w + h t / I (the force pass then overwrites f, t)."""
    for i in range(n):
        for d in range(3):
            vp[i, d] = v[i, d] + h * f[i, d] * invm[i]
            wp[i, d] = w[i, d] + h * t[i, d] * invi[i]


@jit
def drift(x, v, n, box, dt):
    """x += dt v, wrapped into [0, L) on the periodic axes."""
    for i in range(n):
        for d in range(3):
            x[i, d] += dt * v[i, d]
        if box.px:
            x[i, 0] -= box.lx * math.floor(x[i, 0] / box.lx)
        if box.py:
            x[i, 1] -= box.ly * math.floor(x[i, 1] / box.ly)
        if box.pz:
            x[i, 2] -= box.lz * math.floor(x[i, 2] / box.lz)


@jit
def finite(x, v, w, n):
    for i in range(n):
        for d in range(3):
            if not (math.isfinite(x[i, d]) and math.isfinite(v[i, d]) and math.isfinite(w[i, d])):
                return False
    return True


@jit
def run(nsteps, step0, x, v, w, f, t, fext, text, rad, mass, inertia, invm, invi, gravity, n, box, law, dt, cut,
        cap, grid, start, items, cid, hist_j, hist_xi, hist_mr, hist_seen, wall_p, wall_n, wall_xi, wall_mr, diag,
        rec, norec, vp, wp):
    """nsteps of velocity Verlet (kick-drift-forces-kick; forces on entry are those of the current
    state). The dashpots and springs see the velocities predicted at the new time, v_{n+1/2} +
    dt/2 F_n / m (vp, wp: scratch (n, 3)), which halves the restitution error of the half-step
    velocities at dt = t_c / 50 and leaves the undamped scheme symplectic. Returns the number of steps done (fewer if a
    value went non-finite: diag[5] = 1). Contacts are recorded into ``rec`` on the last step only
    (``norec``: an empty (0, 8) array for the others)."""
    for s in range(nsteps):
        kick(v, w, f, t, invm, invi, n, 0.5 * dt)
        drift(x, v, n, box, dt)
        build_cells(x, n, box, cut, cap, grid, start, items, cid)
        r = rec if s == nsteps - 1 else norec
        predict(v, w, f, t, invm, invi, n, 0.5 * dt, vp, wp)
        forces(x, vp, wp, f, t, fext, text, rad, mass, inertia, invm, gravity, n, box, law, dt, grid, start, items, cid,
               hist_j, hist_xi, hist_mr, hist_seen, step0 + s + 1, wall_p, wall_n, wall_xi, wall_mr, diag, r)
        kick(v, w, f, t, invm, invi, n, 0.5 * dt)
        if (s & 255) == 255 or s == nsteps - 1:
            if not finite(x, v, w, n):
                diag[D_NONFINITE] = 1.0
                return s + 1
    return nsteps


@jit
def worst_overlap(x, rad, n, box, grid, start, items):
    """Largest overlap over the smaller radius among all pairs (cells from ``build_cells``)."""
    worst = 0.0
    ncx, ncy, ncz = int(grid[6]), int(grid[7]), int(grid[8])
    for i in range(n):
        cx = min(max(int((x[i, 0] - grid[0]) / grid[3]), 0), ncx - 1)
        cy = min(max(int((x[i, 1] - grid[1]) / grid[4]), 0), ncy - 1)
        cz = min(max(int((x[i, 2] - grid[2]) / grid[5]), 0), ncz - 1)
        for oy in range(-1, 2):
            gy = cy + oy
            if box.py:
                gy = (gy + ncy) % ncy
            elif gy < 0 or gy >= ncy:
                continue
            for oz in range(-1, 2):
                gz = cz + oz
                if box.pz:
                    gz = (gz + ncz) % ncz
                elif gz < 0 or gz >= ncz:
                    continue
                for ox in range(-1, 2):
                    gx = cx + ox
                    if box.px:
                        gx = (gx + ncx) % ncx
                    elif gx < 0 or gx >= ncx:
                        continue
                    c = (gy * ncz + gz) * ncx + gx
                    for k in range(start[c], start[c + 1]):
                        j = items[k]
                        if j <= i:
                            continue
                        d0 = x[i, 0] - x[j, 0]
                        d1 = x[i, 1] - x[j, 1]
                        d2 = x[i, 2] - x[j, 2]
                        if box.px:
                            d0 -= box.lx * math.floor(d0 / box.lx + 0.5)
                        if box.py:
                            d1 -= box.ly * math.floor(d1 / box.ly + 0.5)
                        if box.pz:
                            d2 -= box.lz * math.floor(d2 / box.lz + 0.5)
                        r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                        ov = (rad[i] + rad[j] - r) / min(rad[i], rad[j])
                        if ov > worst:
                            worst = ov
    return worst
