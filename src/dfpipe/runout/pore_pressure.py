"""Evolving basal pore pressure of the runout (scene block ``runout.pore_pressure``, model ``evolving``).

Each particle carries the basal pore-pressure ratio lambda = p_b / (rho g_n h) (state row
``particles.LAM``), which travels with the material (permuted, split and removed with the particle)
and follows

    d(lambda)/dt = -r (lambda - lambda_h) - c (1 - lambda) gamma,
    r = pi^2 D / (4 h^2),   lambda_h = rho_f / rho,   gamma = |u| / h,

- **relaxation**: the excess pore pressure p_b - rho_f g_n h of a layer of thickness h, drained at its
  free surface and undrained at the bed, decays by 1-D diffusion (consolidation) with diffusivity D
  (m2 s-1); its slowest mode, cos(pi z / (2 h)) with z from the bed (z = 0, no flux) to the
  surface (z = h, p_e = 0), decays at exactly r = pi^2 D / (4 h^2), so the law is the one-mode
  truncation of the diffusion series of the basal excess pressure (D-Claw's zeta D term gives
  3 D / h^2, from a parabolic profile: Iverson and George 2014, George and Iverson 2014);
- **dilatancy**: D-Claw's source -3 |u| tan(psi) / (alpha h) in the p_b equation with the
  compressibility alpha = a / (m sigma_e), sigma_e = (1 - lambda) rho g_n h, divided by rho g_n h,
  is -(3 m tan(psi) / a) (1 - lambda) |u| / h. The simplification (documented in docs/runout.md):
  tan(psi) is held constant instead of following m - m_eq(N), so the one coefficient c = 3 m
  tan(psi) / a (``dilatancy_coefficient``) stands for it; c > 0 dilates (p_b falls while the
  material shears), c < 0 contracts (p_b rises towards liquefaction, lambda = 1).

Both terms are linear in lambda with coefficients that are held over a step (h and |u| of the
step), so the step is integrated **exactly**: with a = r - c gamma and b = r lambda_h - c gamma,
lambda(t + dt) = lambda e^(-a dt) + b dt phi(a dt), phi(x) = (1 - e^(-x)) / x. For a >= 0 this is
a convex combination of lambda and the fixed point b / a and so unconditionally stable (D -> inf
or h -> 0 give lambda_h in one step, D -> 0 keeps lambda). The result is clamped to [0, 1]: lambda
> 1 would be a pore pressure above the total normal stress (tension between grains, which the
Coulomb law (1 - lambda) tan(delta) would turn into a negative friction, i.e. a push along the
flow), lambda < 0 a suction the model does not represent (no cavitation limit, no capillarity),
which would raise friction above the dry-grain value. The fixed point of the relaxation alone,
lambda_h = rho_f / rho <= 1, and of contraction alone, 1, lie inside; only dilation (c > 0, which
drives lambda below 0 when it outruns the relaxation) and an initial value on a bound reach the
clamp.

Entrained bed material joins with its own ratio lambda_bed (``entrained_ratio``, default
``erodible_bed.pore_pressure_ratio``): lambda <- (lambda V + lambda_bed dV) / (V + dV), mass-weighted,
which under the runout's one flow density (docs/runout.md, "Mixture density") is volume-weighted;
the pore pressure p_b = lambda rho g_n h of the merged column is then the sum of its parts'.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb

from dfpipe.dispatch import particle_loop

QUARTER_PI2 = 0.25 * math.pi * math.pi  # leading-mode decay rate of 1-D consolidation, in D / h^2
MAX_GROWTH = 700.0  # largest exponent of a growing (dilating) step: e^700 < 1.8e308, then the clamp

# The law as the kernels take it: D (m2 s-1), lambda_h = rho_f / rho (-), c (-), the thickness
# floor h_min (m) of the rates (runout.min_thickness, as in the resistance)
PoreLaw = namedtuple("PoreLaw", "diffusivity hydrostatic dilatancy h_min")


@nb.njit(inline="always")
def step_ratio(lam, dt, h, s, law):
    """lambda after a step dt of thickness h (m) and speed s (m s-1): the exact solution of
    d(lambda)/dt = -r (lambda - lambda_h) - c (1 - lambda) s / h over the step, clamped to [0, 1]."""
    hh = max(h, law.h_min)
    r = QUARTER_PI2 * law.diffusivity / (hh * hh)
    cg = law.dilatancy * s / hh
    a = r - cg
    b = r * law.hydrostatic - cg
    x = a * dt
    if x > 1e-8:
        e = math.exp(-x)
        out = lam * e + b * (-math.expm1(-x)) / a
    elif x < -1e-8:
        x = max(x, -MAX_GROWTH)
        out = lam * math.exp(-x) + b * (-math.expm1(-x)) / a
    else:  # a dt ~ 0: phi(x) = 1 - x / 2
        out = lam * (1.0 - x) + b * dt * (1.0 - 0.5 * x)
    return min(max(out, 0.0), 1.0)


@particle_loop()
def evolve(lam, h, ux, uy, uz, n, dt, law):
    """Advance each particle's ratio over the step (after the kick: its new speed)."""
    for i in nb.prange(n):
        s = math.sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i])
        lam[i] = step_ratio(lam[i], dt, h[i], s, law)


@particle_loop()
def mix_entrained(lam, vol_before, vol, n, lam_bed):
    """Mass- (here volume-) weighted ratio of a particle that took in bed material with ratio lam_bed."""
    for i in nb.prange(n):
        dv = vol[i] - vol_before[i]
        if dv > 0.0:
            lam[i] = min(max((lam[i] * vol_before[i] + lam_bed * dv) / vol[i], 0.0), 1.0)


@particle_loop()
def friction_factor(lam, n, out):
    """1 - lambda: the factor on the Coulomb coefficient (effective normal stress)."""
    for i in nb.prange(n):
        out[i] = 1.0 - lam[i]


@particle_loop()
def basal_pressure(lam, h, gn, n, rho, out):
    """p_b = lambda rho g_n h (kPa)."""
    for i in nb.prange(n):
        out[i] = 1e-3 * lam[i] * rho * gn[i] * h[i]
