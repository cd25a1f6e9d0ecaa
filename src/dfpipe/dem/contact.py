"""Contact law of the discrete-element engine: parameters, damping from restitution, contact time,
time step and its stability bound (formulas in docs/dem.md).

Normal: linear spring-dashpot F_n = k_n delta - gamma_n v_n (delta the overlap, v_n the normal
relative velocity, no cut-off of the small attractive tail at the end of a contact, so the closed
forms below hold exactly). With the reduced mass m* = 1 / (1/m_i + 1/m_j) (a wall or fixed particle
has 1/m = 0), omega_0 = sqrt(k_n / m*) and the damping ratio zeta = gamma_n / (2 sqrt(m* k_n)):

    zeta = -ln e / sqrt(pi^2 + ln^2 e)        (mass independent: one number for every pair)
    t_c  = pi / (omega_0 sqrt(1 - zeta^2))    (contact time)
    e    = exp(-pi zeta / sqrt(1 - zeta^2))

As e -> 0, zeta -> 1 (critical damping) and t_c -> infinity; zeta is capped at ZETA_MAX (e below
E_FLOOR behaves as E_FLOOR, no rebound to 2e-7) so that t_c and the time step stay finite.

Tangential: Cundall & Strack (1979) spring k_t (default 2/7 k_n: the tangential oscillation of two
solid spheres then has the normal one's frequency) with a dashpot of ratio zeta_t, Coulomb limit
mu F_n. Rolling: type C elastic-plastic spring-dashpot of Ai, Chen, Rotter & Ooi (2011), stiffness
k_r = 2.25 k_n mu_r^2 R*^2, limit torque mu_r R* F_n, viscous part off at the limit.
"""

from __future__ import annotations

import math
from collections import namedtuple

from dfpipe.errors import InputError

ZETA_MAX = 0.98
E_FLOOR = math.exp(-math.pi * ZETA_MAX / math.sqrt(1.0 - ZETA_MAX**2))  # 1.9e-7
DT_FRACTION = 1.0 / 50.0  # default time step: t_c / 50 (MercuryDPM's examples' choice)

# The record the force kernel reads. kn, kt (N/m); zn, zt: normal and tangential damping ratios;
# mu, mu_w: Coulomb coefficients between particles and with walls; mur, mur_w: rolling coefficients
# (dimensionless, lever arm mu_r R*); zr: rolling damping ratio (Ai et al. 2011 eta_r)
Law = namedtuple("Law", "kn kt zn zt mu mu_w mur mur_w zr")


def damping_ratio(e: float) -> float:
    """zeta from the restitution coefficient (capped at ZETA_MAX; e in (0, 1])."""
    check_restitution(e)
    le = -math.log(e)
    return min(le / math.sqrt(math.pi**2 + le * le), ZETA_MAX)


def restitution(zeta: float) -> float:
    """e from the damping ratio (inverse of damping_ratio for zeta < ZETA_MAX)."""
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


def contact_time(kn: float, mstar: float, zeta: float) -> float:
    """Duration of a linear spring-dashpot contact: pi / sqrt(k/m* - (zeta sqrt(k/m*))^2)."""
    w0 = math.sqrt(kn / mstar)
    return math.pi / (w0 * math.sqrt(1.0 - zeta * zeta))


def stability_bound(kn: float, mstar: float, zeta: float) -> float:
    """Largest stable step of velocity Verlet for a damped linear oscillator:
    (2 / omega_0) (sqrt(1 + zeta^2) - zeta). Stated for the stiffest pair (smallest m*)."""
    w0 = math.sqrt(kn / mstar)
    return 2.0 / w0 * (math.sqrt(1.0 + zeta * zeta) - zeta)


def check_restitution(e: float, key: str = "dem.restitution") -> None:
    if not (isinstance(e, (int, float)) and math.isfinite(e) and 0.0 < e <= 1.0):
        raise InputError(f"restitution coefficient must lie in (0, 1], got {e}", key=key)


def _check_nonneg(value, key):
    if not (math.isfinite(value) and value >= 0.0):
        raise InputError(f"must be a finite value >= 0, got {value}", key=key)


def make_law(kn: float, e: float, mu: float, mu_wall: float | None = None, mu_roll: float = 0.0,
             mu_roll_wall: float | None = None, kt_ratio: float = 2.0 / 7.0, e_t: float | None = None,
             roll_damping: float = 0.3) -> Law:
    """A contact law from stiffness, restitution and friction coefficients.

    e_t: the tangential dashpot's ratio expressed as a restitution (default: e, i.e. zeta_t = zeta_n);
    roll_damping: Ai et al.'s eta_r (fraction of critical rolling damping).
    """
    if not (math.isfinite(kn) and kn > 0.0):
        raise InputError(f"normal stiffness must be finite and > 0, got {kn}", key="dem.stiffness")
    zn = damping_ratio(e)
    zt = zn if e_t is None else damping_ratio(e_t)
    mu_wall = mu if mu_wall is None else mu_wall
    mu_roll_wall = mu_roll if mu_roll_wall is None else mu_roll_wall
    for val, key in ((mu, "dem.friction"), (mu_wall, "dem.wall_friction"), (mu_roll, "dem.rolling_friction"),
                     (mu_roll_wall, "dem.wall_rolling_friction"), (kt_ratio, "dem.kt_ratio"),
                     (roll_damping, "dem.rolling_damping")):
        _check_nonneg(val, key)
    return Law(float(kn), float(kt_ratio * kn), zn, zt, float(mu), float(mu_wall), float(mu_roll),
               float(mu_roll_wall), float(roll_damping))


def time_step(law: Law, m_min: float, fraction: float = DT_FRACTION) -> float:
    """dt = fraction * t_c of the shortest contact: two of the lightest particles (m* = m_min / 2)."""
    return fraction * contact_time(law.kn, 0.5 * m_min, law.zn)


def check_time_step(dt: float, law: Law, m_min: float) -> None:
    """InputError if dt is not finite and positive or exceeds the stability bound of the stiffest
    pair (two of the lightest particles, m* = m_min / 2). The tangential spring with kt = 2/7 kn has
    the same frequency for solid spheres; a larger kt ratio tightens the bound by sqrt(3.5 kt/kn)."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise InputError(f"time step must be finite and > 0, got {dt}", key="dem.time_step")
    k_eff = max(law.kn, 3.5 * law.kt)
    bound = stability_bound(k_eff, 0.5 * m_min, law.zn)
    if dt > bound:
        raise InputError(f"time step {dt:.4g} s exceeds the stability bound {bound:.4g} s "
                         f"(t_c = {contact_time(law.kn, 0.5 * m_min, law.zn):.4g} s)", key="dem.time_step")
