"""Bed-load laws against the Shields number (dimensionless bed shear stress).

theta = tau_b / ((rho_s - rho_f) g d); Einstein number q* = q_b / sqrt(R g d^3), R = rho_s/rho_f - 1.

  Meyer-Peter & Mueller (1948):   q* = 8 (theta - 0.047)^1.5
  Wong & Parker (2006) (their re-analysis of the MPM data): q* = 3.97 (theta - 0.0495)^1.5

Both were fitted for theta up to about 0.2-0.3 (plane-bed gravel); the case's Shields numbers
(~2-20) lie far outside that range, so the comparison is an extrapolation (sheet flow).
"""

from __future__ import annotations

import math

import numpy as np

from dfpipe.errors import InputError

LAWS = {"mpm": (8.0, 0.047), "wong_parker": (3.97, 0.0495)}


def shields(tau_b, rho_s, rho_f, g, d):
    return np.asarray(tau_b, dtype=float) / ((rho_s - rho_f) * g * d)


def einstein_number(q, rho_s, rho_f, g, d):
    """q (m^2/s, solid volume per width) -> q*."""
    return np.asarray(q, dtype=float) / math.sqrt((rho_s / rho_f - 1.0) * g * d**3)


def bedload_qstar(theta, law: str = "mpm"):
    if law not in LAWS:
        raise InputError(f"unknown bed-load law {law!r} (one of {sorted(LAWS)})", key="sediment.bedload_law")
    a, tc = LAWS[law]
    th = np.asarray(theta, dtype=float)
    return a * np.clip(th - tc, 0.0, None) ** 1.5
