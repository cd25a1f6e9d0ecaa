"""Exact solution of the granular dam break on a rigid incline with Coulomb friction.

Mangeney, Heinrich & Roche (2000), PAGEOPH 157:1081-1096; Faccanoni & Mangeney
(2013), Int. J. Numer. Anal. Meth. Geomech. 37:1408-1433. Savage-Hutter equations in
the slope-aligned frame: ``s`` down-slope, thickness ``h`` normal to the bed, velocity
``u`` parallel to it, earth-pressure coefficient ``k``:

    h_t + (h u)_s = 0,   (h u)_t + (h u^2 + k g cos(theta) h^2 / 2)_s = h m,
    m = g sin(theta) - g cos(theta) tan(delta)   (flow moving down-slope).

The reservoir of thickness ``h0`` at rest fills ``s <= s0``; downstream is dry.
Substituting s' = s - m t^2 / 2, u' = u - m t turns it into Ritter's frictionless
dam break with gravity k g cos(theta). Valid for delta <= theta (m >= 0), and for a
finite reservoir of length L only until the back rarefaction reaches the front fan,
t < L / (2 c0), which :func:`fan_meeting_time` gives. Imports no solver.
"""

from __future__ import annotations

import math

import numpy as np

G = 9.81


def acceleration(theta_deg: float, delta_deg: float, g: float = G) -> float:
    """m = g sin(theta) - g cos(theta) tan(delta), m s-2."""
    th, de = math.radians(theta_deg), math.radians(delta_deg)
    return g * math.sin(th) - g * math.cos(th) * math.tan(de)


def wave_speed(h0: float, theta_deg: float, k: float = 1.0, g: float = G) -> float:
    """c0 = sqrt(k g h0 cos(theta)), m s-1."""
    return math.sqrt(k * g * h0 * math.cos(math.radians(theta_deg)))


def fan_meeting_time(length: float, h0: float, theta_deg: float, k: float = 1.0, g: float = G) -> float:
    """Time when the back rarefaction of a reservoir of slope length ``length`` meets the front fan."""
    return length / (2.0 * wave_speed(h0, theta_deg, k, g))


def front_position(t: float, h0: float, theta_deg: float, delta_deg: float, s0: float = 0.0,
                   k: float = 1.0, g: float = G) -> float:
    """Slope position of the (zero-thickness) front x_B = s0 + 2 c0 t + m t^2 / 2."""
    m = acceleration(theta_deg, delta_deg, g)
    return s0 + 2.0 * wave_speed(h0, theta_deg, k, g) * t + 0.5 * m * t * t


def tail_position(t: float, h0: float, theta_deg: float, delta_deg: float, s0: float = 0.0,
                  k: float = 1.0, g: float = G) -> float:
    """Slope position of the rarefaction tail x_A = s0 - c0 t + m t^2 / 2."""
    m = acceleration(theta_deg, delta_deg, g)
    return s0 - wave_speed(h0, theta_deg, k, g) * t + 0.5 * m * t * t


def solution(s, t: float, h0: float, theta_deg: float, delta_deg: float, s0: float = 0.0,
             k: float = 1.0, g: float = G):
    """Thickness h (m, bed-normal) and velocity u (m s-1, down-slope) at slope positions ``s``.

    Outside the flow (s beyond the front) h = 0 and u = 0.
    """
    if delta_deg > theta_deg:
        raise ValueError("the dam-break solution needs delta <= theta")
    s = np.asarray(s, dtype=float)
    m = acceleration(theta_deg, delta_deg, g)
    c0 = wave_speed(h0, theta_deg, k, g)
    gp = k * g * math.cos(math.radians(theta_deg))
    h = np.zeros_like(s)
    u = np.zeros_like(s)
    if t <= 0.0:
        h[s <= s0] = h0
        return h, u
    xa = s0 - c0 * t + 0.5 * m * t * t
    xb = s0 + 2.0 * c0 * t + 0.5 * m * t * t
    quiet = s <= xa
    fan = (s > xa) & (s <= xb)
    h[quiet] = h0
    u[quiet] = m * t
    xi = (s[fan] - s0) / t
    h[fan] = (2.0 * c0 - xi + 0.5 * m * t) ** 2 / (9.0 * gp)
    u[fan] = (2.0 / 3.0) * (xi + c0 + m * t)
    return h, u


def front_at_threshold(t: float, h0: float, theta_deg: float, delta_deg: float, threshold: float,
                       s0: float = 0.0, k: float = 1.0, g: float = G) -> float:
    """Farthest slope position where the exact thickness exceeds ``threshold`` (m)."""
    m = acceleration(theta_deg, delta_deg, g)
    c0 = wave_speed(h0, theta_deg, k, g)
    gp = k * g * math.cos(math.radians(theta_deg))
    # h = (2 c0 - xi + m t / 2)^2 / (9 gp) = threshold  =>  xi = 2 c0 + m t / 2 - 3 sqrt(gp threshold)
    xi = 2.0 * c0 + 0.5 * m * t - 3.0 * math.sqrt(gp * threshold)
    return s0 + xi * t
