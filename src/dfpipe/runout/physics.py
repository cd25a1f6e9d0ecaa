"""Per-particle physics without neighbours: earth pressure, time step, gravity + pressure
kick with the implicit basal resistance, entrainment demand, drift.

Basal resistance per unit mass is written as  A + B s + C s^2  (s the speed); the laws, their
codes and the meaning of their parameters p0, p1 are the table ``laws.LAWS``:
  manning_coulomb  A = g_n tan_delta,            C = g_n manning_n^2 / h^(4/3)   (eqs. 5-7)
  voellmy          A = g_n mu,                   C = g / (xi h)
  bingham          A = 1.5 tau_y / (rho h),      B = 3 eta_b / (rho h^2)
  pouliquen_forterre  A = g_n mu(h, s / sqrt(g_n h))  (pf_friction; own branch, pf_implicit_speed)
It is integrated backward in time on the speed after the driving forces:
s_new = s* - dt (A + B s_new + C s_new^2), and s_new = 0 when s* <= dt A. So friction
can stop a particle within a step but never reverse it, and a stiff Manning or
Bingham term (thin, fast flow) needs no small time step.

bingham_exact replaces the linear law by the basal stress of the Bingham plug-flow
profile, the root tau_b >= tau_y of 2 tau_b^3 - 3 (tau_y + 2 eta_b s / h) tau_b^2 +
tau_y^3 = 0 (``bingham_plug_stress``), integrated backward in time the same way.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb

from dfpipe.dispatch import jit, particle_loop
from dfpipe.runout.laws import (BINGHAM, BINGHAM_EXACT, MANNING_COULOMB, POULIQUEN_FORTERRE,  # noqa: F401
                                VOELLMY)

# The basal law as the kernels take it: code and parameters p0, p1 (named per law in laws.LAWS),
# flow density rho (kg m-3), gravity g (m s-2), thickness floor h_min (m) of the resistance terms;
# then the parameters of pouliquen_forterre beyond p0 = mu1, p1 = mu2 (laws.LAWS, ``extra``): start
# friction mu3 (-), flow-rule slope beta (-), h_stop length L (m), Froude offset Gamma (-), blend
# exponent gamma (-), left at their defaults by the other laws. Flat: numba's parallel loops
# cannot take a record nested in a record.
GRANULAR_FIELDS = ("mu3", "beta", "length", "froude_offset", "exponent")
BasalLaw = namedtuple("BasalLaw", ("code", "p0", "p1", "rho", "g", "h_min") + GRANULAR_FIELDS,
                      defaults=(0.0, 1.0, 1.0, 0.0, 1e-3))

# The erodible bed as entrainment_demand takes it: left (m3 per terrain cell, remaining erodible
# volume), tan_phi of the bed friction angle, cohesion (Pa), pore_pressure_ratio lambda (-),
# density of the bed (kg m-3), basal_velocity_factor beta (u_b = beta |u|), min_speed (m s-1)
BedStrength = namedtuple("BedStrength", "left tan_phi cohesion pore_pressure_ratio density "
                                        "basal_velocity_factor min_speed")


@nb.njit(inline="always")
def resistance(law, gn, h):
    """(A, B, C) of the basal resistance A + B s + C s^2 (per unit mass); bingham_exact
    is not of this form (see bingham_plug_stress)."""
    if law.code == MANNING_COULOMB:
        tan_delta, manning_n = law.p0, law.p1
        return gn * tan_delta, 0.0, gn * manning_n * manning_n / h ** (4.0 / 3.0)
    if law.code == VOELLMY:
        mu, xi = law.p0, law.p1
        return gn * mu, 0.0, law.g / (xi * h)
    tau_y, eta_b = law.p0, law.p1
    rho = law.rho
    return 1.5 * tau_y / (rho * h), 3.0 * eta_b / (rho * h * h), 0.0


@nb.njit(inline="always")
def bingham_plug_stress(tau_y, eta_b, s, h, q):
    """Basal stress T >= tau_y of a Bingham layer (plastic viscosity eta_b) of thickness h moving
    at depth-averaged speed s: the root of 2 q T^3 - 3 (tau_y + 2 eta_b s / h) T^2 + tau_y^3 = 0.

    q = 1 is the plug-flow law itself (integral of the sheared-layer-plus-plug velocity
    profile: s = h T (1 - x)^2 (2 + x) / (6 eta_b), x = tau_y / T). q = 1 + 3 eta_b dt /
    (rho h^2) with s the speed before friction gives the backward-Euler stress of the
    kick (s_new = s - dt T / (rho h) substituted into the law is again this cubic).
    In x the cubic reads x^3 - 3 m x + 2 q = 0 (m = 1 + 2 eta_b s / (h tau_y)), convex and
    decreasing on [0, 1]: Newton from x = 0 climbs monotonically to the root without
    overshooting (its first step, x = 2q / (3m), is the linear law 1.5 tau_y + 3 eta_b s / h).
    Needs m >= (1 + 2q) / 3 (a root x <= 1, i.e. a moving particle for q > 1).
    """
    if tau_y <= 0.0:
        return 3.0 * eta_b * s / (h * q)  # Newtonian limit: 2 q T = 6 eta_b s / h
    if eta_b <= 0.0:
        return tau_y  # rigid-plastic: the stress is the yield stress at any speed
    m = 1.0 + 2.0 * eta_b * s / (h * tau_y)
    x = 0.0
    for _ in range(100):  # quadratic convergence: ~5 steps; linear only at s -> 0 (double root)
        step = (x * x * x - 3.0 * m * x + 2.0 * q) / (3.0 * (x * x - m))
        x -= step
        if -step <= 1e-15 * x:
            break
    return tau_y / min(x, 1.0)


@nb.njit(inline="always")
def pf_friction(law, gn, h, s):
    """(mu, dmu/ds, mu_start) of Pouliquen & Forterre (2002) at thickness h, speed s:
    Fr = s / sqrt(g_n h); mu_dyn(h, Fr) = mu1 + (mu2 - mu1) / (beta h / (L (Fr + Gamma)) + 1) for
    Fr >= beta (Gamma: Forterre & Pouliquen 2003); mu_start(h) = mu3 + (mu2 - mu1) / (h / L + 1);
    mu = (Fr / beta)^gamma (mu_dyn(h, beta) - mu_start(h)) + mu_start(h) for Fr < beta."""
    mu1, dmu, beta, ell = law.p0, law.p1 - law.p0, law.beta, law.length
    c = math.sqrt(max(gn, 1e-12) * h)
    fr = s / c
    mu_start = law.mu3 + dmu / (h / ell + 1.0)
    k = beta * h / ell
    if fr >= beta:
        x = fr + law.froude_offset
        return mu1 + dmu * x / (x + k), dmu * k / ((x + k) * (x + k) * c), mu_start
    x = beta + law.froude_offset
    mu_b = mu1 + dmu * x / (x + k)
    if fr <= 0.0:
        return mu_start, 0.0, mu_start
    q = (fr / beta) ** law.exponent
    return q * (mu_b - mu_start) + mu_start, law.exponent * q / fr * (mu_b - mu_start) / c, mu_start


@nb.njit(inline="always")
def pf_implicit_speed(law, s, dt, gn, h):
    """Backward Euler s_new = s - dt g_n mu(h, s_new): 0 where s <= dt g_n mu_start(h) (a layer
    at rest starts only where the driving exceeds the start friction); else the root in the
    bracket [s - dt g_n mu_max, s - dt g_n mu_min] (mu's bounds over all Fr), by Newton kept
    inside the bracket (bisection where it would leave it)."""
    if gn <= 0.0:  # no normal load: no friction (as the Coulomb laws, A = g_n mu)
        return s - dt * gn * law.p1
    _, _, mu_start = pf_friction(law, gn, h, 0.0)
    a = dt * gn
    if s <= a * mu_start:
        return 0.0
    x = law.beta + law.froude_offset
    k = law.beta * h / law.length
    mu_b = law.p0 + (law.p1 - law.p0) * x / (x + k)
    lo = max(s - a * max(law.p1, mu_start), 0.0)
    hi = s - a * min(mu_b, mu_start)
    v = hi
    for _ in range(100):
        mu, dmu, _ = pf_friction(law, gn, h, v)
        f = v - s + a * mu
        if f > 0.0:
            hi = v
        else:
            lo = v
        df = 1.0 + a * dmu
        vn = v - f / df if df > 0.0 else 0.5 * (lo + hi)
        if not (lo < vn < hi):
            vn = 0.5 * (lo + hi)
        if abs(vn - v) <= 1e-14 * s or hi - lo <= 1e-14 * s:
            return vn
        v = vn
    return v


@nb.njit(inline="always")
def implicit_speed(law, s, dt, gn, h):
    """Speed after the backward-Euler friction step from speed s (0: stopped this step)."""
    if law.code == POULIQUEN_FORTERRE:
        return pf_implicit_speed(law, s, dt, gn, h)
    if law.code == BINGHAM_EXACT:
        tau_y, eta_b = law.p0, law.p1
        a = dt / (law.rho * h)  # stress -> speed change over the step
        if s <= a * tau_y:
            return 0.0
        t = bingham_plug_stress(tau_y, eta_b, s, h, 1.0 + 3.0 * eta_b * a / h)
        return max(s - a * t, 0.0)
    fa, fb, fc = resistance(law, gn, h)
    r = s - dt * fa
    if r <= 0.0:
        return 0.0
    q = 1.0 + dt * fb
    return 2.0 * r / (q + math.sqrt(q * q + 4.0 * fc * dt * r))


@nb.njit(inline="always")
def basal_stress(law, gn, h, s):
    """Basal shear stress (Pa) at speed s."""
    if law.code == POULIQUEN_FORTERRE:
        return law.rho * h * gn * pf_friction(law, gn, h, s)[0]
    if law.code == BINGHAM_EXACT:
        return bingham_plug_stress(law.p0, law.p1, s, h, 1.0)
    fa, fb, fc = resistance(law, gn, h)
    return law.rho * h * (fa + fb * s + fc * s * s)


@particle_loop()
def pressure_coefficients(d, nz, gn, div, n, k_expand, k_compress, pc, snd, h, kcur):
    """Earth-pressure coefficient (active where the flow expands, passive where it
    compresses), pressure coefficient pc = k g_n cos(theta), wave speed sqrt(k g_n h),
    and the bed-normal thickness h = d cos(theta)."""
    for i in nb.prange(n):
        k = k_expand if div[i] >= 0.0 else k_compress
        hi = d[i] * nz[i]
        h[i] = hi
        kcur[i] = k
        pc[i] = k * gn[i] * nz[i]
        snd[i] = math.sqrt(k * gn[i] * hi)


@particle_loop()
def max_rate(ux, uy, uz, ell, snd, fx, fy, n, out):
    """Per particle max((c + |u|)/ell, sqrt(|f|/ell)), whose maximum sets the time step
    (CFL on wave speed plus velocity, and a force limit for particles pushed hard, e.g.
    just after a split)."""
    for i in nb.prange(n):
        s = math.sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i])
        f = math.sqrt(fx[i] * fx[i] + fy[i] * fy[i])
        out[i] = max((snd[i] + s) / ell[i], math.sqrt(f / ell[i]))


@nb.njit(inline="always")
def with_factor(law, f):
    """The law with its rate-independent part p0 times f (the per-particle effective-stress factor
    1 - lambda of the evolving pore pressure, ``pore_pressure``; 1 otherwise)."""
    return BasalLaw(law.code, law.p0 * f, law.p1, law.rho, law.g, law.h_min, law.mu3, law.beta, law.length,
                    law.froude_offset, law.exponent)


@particle_loop()
def kick(ux, uy, uz, fx, fy, bed_at, h, n, dt, law, fric):
    """u <- friction(u + dt (gravity along the bed + pressure)), in 3-D tangent vectors;
    bed_at: the bed at the particles (``bed.BedSample``), law: ``BasalLaw``; fric: per particle,
    the factor on the law's p0 (``with_factor``).

    The horizontal force (fx, fy) is a horizontal gradient; mapped to the bed surface
    it becomes (I - grad b grad b^T cos^2(theta)) f, lifted to 3-D with z = f . grad b.
    Gravity along the bed: (-g b_x, -g b_y, -g (b_x^2 + b_y^2)) cos^2(theta).
    """
    bx, by, nz, gn = bed_at.bx, bed_at.by, bed_at.nz, bed_at.gn
    g = law.g
    h_min = law.h_min
    for i in nb.prange(n):
        c2 = nz[i] * nz[i]
        bxi = bx[i]
        byi = by[i]
        proj = (bxi * fx[i] + byi * fy[i]) * c2
        gx = fx[i] - bxi * proj
        gy = fy[i] - byi * proj
        ax = gx - g * bxi * c2
        ay = gy - g * byi * c2
        az = gx * bxi + gy * byi - g * (bxi * bxi + byi * byi) * c2
        a = ux[i] + dt * ax
        b = uy[i] + dt * ay
        c = uz[i] + dt * az
        s = math.sqrt(a * a + b * b + c * c)
        snew = implicit_speed(with_factor(law, fric[i]), s, dt, gn[i], max(h[i], h_min))
        f = snew / s if snew > 0.0 else 0.0
        ux[i] = a * f
        uy[i] = b * f
        uz[i] = c * f


@particle_loop()
def entrainment_demand(ux, uy, uz, vol, h, bed_at, n, dt, law, bed, demand, fric):
    """Volume each particle would entrain this step (eq. 8 of Dolojan et al. 2026):

    E = (tau_b - tau_yield) / (rho_bed u_b),  tau_b = rho h (A + B s + C s^2) (or the
    plug-flow stress of bingham_exact),
    tau_yield = c + (1 - lambda) rho g_n h tan(phi_bed)  (Mohr-Coulomb with pore pressure),
    u_b = beta s; volume E dt V / h (eq. 11: the particle's bed area is V / h).
    Zero below u_min (the rate has u_b in its denominator), where tau_b <= tau_yield,
    and where the cell has no erodible depth left. bed_at: ``bed.BedSample``; law: ``BasalLaw``;
    bed: ``BedStrength``; fric: the per-particle factor on the law's p0 (``with_factor``).
    """
    gn, cell = bed_at.gn, bed_at.cell
    left, tan_bed, cohesion, lam, rho_bed = bed.left, bed.tan_phi, bed.cohesion, bed.pore_pressure_ratio, bed.density
    beta, u_min, h_min, rho = bed.basal_velocity_factor, bed.min_speed, law.h_min, law.rho
    for i in nb.prange(n):
        demand[i] = 0.0
        if left[cell[i]] <= 0.0:
            continue
        s = math.sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i])
        if s <= u_min:
            continue
        hi = max(h[i], h_min)
        tau_b = basal_stress(with_factor(law, fric[i]), gn[i], hi, s)
        tau_y = cohesion + (1.0 - lam) * rho * gn[i] * hi * tan_bed
        if tau_b > tau_y:
            e = (tau_b - tau_y) / (rho_bed * beta * s)
            demand[i] = e * dt * vol[i] / hi


@jit
def apply_entrainment(demand, cell, vol, ux, uy, uz, n, left, eroded, touched, cell_demand):
    """Share each cell's remaining erodible volume among the particles that ask for it,
    add it to their volume at zero momentum (the bed material joins at rest: V u is
    kept, the last term of eq. 2 with the bed velocity zero), take it off the bed.
    The flow has one density: the joining volume takes the flow's density, so rho V u is
    the particle's momentum before and after (the bed density enters only the rate).
    Returns (number of touched cells, volume entrained this step)."""
    nt = 0
    for i in range(n):
        if demand[i] > 0.0:
            c = cell[i]
            if cell_demand[c] == 0.0:
                touched[nt] = c
                nt += 1
            cell_demand[c] += demand[i]
    for k in range(nt):  # cell_demand becomes the share each asker gets
        c = touched[k]
        cell_demand[c] = min(1.0, left[c] / cell_demand[c])
    total = 0.0
    for i in range(n):
        dv = demand[i]
        if dv > 0.0:
            c = cell[i]
            dv *= cell_demand[c]
            v0 = vol[i]
            vol[i] = v0 + dv
            f = v0 / vol[i]
            ux[i] *= f
            uy[i] *= f
            uz[i] *= f
            eroded[c] += dv
            left[c] -= dv
            total += dv
    for k in range(nt):
        c = touched[k]
        if left[c] < 1e-12 * (left[c] + eroded[c]):
            left[c] = 0.0  # exhausted (round-off)
        cell_demand[c] = 0.0
    return nt, total


@particle_loop()
def drift(x, y, ux, uy, n, dt, xold, yold):
    for i in nb.prange(n):
        xold[i] = x[i]
        yold[i] = y[i]
        x[i] += dt * ux[i]
        y[i] += dt * uy[i]


@particle_loop()
def kinetic_energy(ux, uy, uz, vol, n):
    e = 0.0
    for i in nb.prange(n):
        e += 0.5 * vol[i] * (ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i])
    return e
