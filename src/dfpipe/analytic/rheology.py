"""Closed-form references for the rheology stage (imports no solver).

Concentric cylinders (bob R_b rotating at Omega, cup R_c, immersed length h,
torque M), from the Krieger integral Omega = 1/2 int rate(tau)/tau dtau
(Steffe, Rheological Methods in Food Process Engineering, 2nd ed., ch. 3):
Newtonian (Margules), power law, Bingham (Reiner-Riwlin, with the plug radius
R_p = sqrt(M / (2 pi h tau_y)) when it lies inside the gap). Also the moments of
a truncated normal distribution and the correlation of two log-linear laws that
share C_v.
"""

from __future__ import annotations

import math


def newtonian_omega(torque: float, mu: float, r_bob: float, r_cup: float, length: float) -> float:
    """Margules: Omega = M / (4 pi h mu) (1/R_b^2 - 1/R_c^2)."""
    return torque / (4.0 * math.pi * length * mu) * (1.0 / r_bob**2 - 1.0 / r_cup**2)


def power_law_omega(torque: float, k: float, n: float, r_bob: float, r_cup: float, length: float) -> float:
    """Omega = (n/2) (tau_b / K)^(1/n) (1 - (R_b/R_c)^(2/n)), tau_b = M / (2 pi h R_b^2)."""
    tau_b = torque / (2.0 * math.pi * length * r_bob**2)
    return 0.5 * n * (tau_b / k) ** (1.0 / n) * (1.0 - (r_bob / r_cup) ** (2.0 / n))


def reiner_riwlin_omega(torque: float, tau_y: float, mu_b: float, r_bob: float, r_cup: float, length: float) -> float:
    """Bingham: Omega = M/(4 pi h mu_B) (1/R_b^2 - 1/R^2) - (tau_y/mu_B) ln(R/R_b), R = min(R_c, R_p)."""
    if tau_y > 0:
        r_plug = math.sqrt(torque / (2.0 * math.pi * length * tau_y))
        if r_plug <= r_bob:
            return 0.0
        r_outer = min(r_cup, r_plug)
    else:
        r_outer = r_cup
    return (torque / (4.0 * math.pi * length * mu_b) * (1.0 / r_bob**2 - 1.0 / r_outer**2)
            - tau_y / mu_b * math.log(r_outer / r_bob))


def truncated_normal_moments(mean: float, sd: float, lower: float, upper: float) -> tuple[float, float]:
    """Mean and variance of N(mean, sd^2) truncated to [lower, upper]."""
    a, b = (lower - mean) / sd, (upper - mean) / sd
    pdf = lambda z: math.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)  # noqa: E731
    cdf = lambda z: 0.5 * (1.0 + math.erf(z / math.sqrt(2.0)))  # noqa: E731
    z = cdf(b) - cdf(a)
    m = mean + sd * (pdf(a) - pdf(b)) / z
    var = sd**2 * (1.0 + (a * pdf(a) - b * pdf(b)) / z - ((pdf(a) - pdf(b)) / z) ** 2)
    return m, var


def shared_cv_log_correlation(beta1: float, s1: float, beta2: float, s2: float, rho_residual: float,
                              var_cv: float) -> float:
    """corr(log y1, log y2) for log y_i = a_i + beta_i C_v + e_i, Var C_v = var_cv, corr(e1, e2) = rho.

    The same in any log base if beta_i and s_i use that base.
    """
    cov = beta1 * beta2 * var_cv + rho_residual * s1 * s2
    return cov / math.sqrt((beta1**2 * var_cv + s1**2) * (beta2**2 * var_cv + s2**2))
