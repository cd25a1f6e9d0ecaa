"""Plane Poiseuille flow between walls at y = 0 and y = 2h driven by a body force a (m/s2).

Newtonian (kinematic viscosity nu): u(y) = a/(2 nu) y (2h - y).
Bingham (density rho, yield stress tau_B, plastic viscosity eta_B), G = rho a:
plug half-width y0 = tau_B / G (about the centre line), no flow if y0 >= h;
with s = |y - h| the distance from the centre line,
u = G/(2 eta_B) [(h^2 - s^2) - 2 y0 (h - s)] for s >= y0, u_plug = G (h - y0)^2 / (2 eta_B);
flux per unit width Q = (2 G h^3/(3 eta_B)) [1 - 1.5 (y0/h) + 0.5 (y0/h)^3].
(Reference notes sec. 3.5; Bird, Dai & Yarusso 1983.)
"""

from __future__ import annotations

import numpy as np


def newtonian_velocity(y, h, a, nu):
    y = np.asarray(y, dtype=float)
    return a / (2.0 * nu) * y * (2.0 * h - y)


def newtonian_flux(h, a, nu):
    return a * (2.0 * h) ** 3 / (12.0 * nu)


def bingham_plug_half_width(h, rho, a, tau_b):
    return min(tau_b / (rho * a), h)


def bingham_velocity(y, h, rho, a, tau_b, eta_b):
    g = rho * a
    y0 = bingham_plug_half_width(h, rho, a, tau_b)
    s = np.abs(np.asarray(y, dtype=float) - h)
    s = np.maximum(s, y0)
    return g / (2.0 * eta_b) * ((h * h - s * s) - 2.0 * y0 * (h - s))


def bingham_flux(h, rho, a, tau_b, eta_b):
    g = rho * a
    y0 = bingham_plug_half_width(h, rho, a, tau_b)
    x = y0 / h
    return 2.0 * g * h**3 / (3.0 * eta_b) * (1.0 - 1.5 * x + 0.5 * x**3)
