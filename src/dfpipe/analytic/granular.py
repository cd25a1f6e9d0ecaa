"""Exact references for the granular incline stage (imports no solver).

Bagnold limit of Kano's micropolar model (Kano, Shimosaka & Hidaka 1996; docs/granular.md):
steady uniform flow of depth h on a slope theta, constant bulk density rho and stiffness C
(kg m-1). With zero shear stress at the free surface the u-equation integrates to
C w (2/5 u' + omega/2) = rho g sin(theta) (h - y). Where couple stresses vanish the spin follows
omega = -u'/2, so w = sqrt(3/20) |u'| and the stress is (3/20)^(3/2) C u'^2:

    u(y) = u_b + (2/3) A [h^(3/2) - (h - y)^(3/2)],   A = sqrt(rho g sin(theta) / ((3/20)^(3/2) C)).

Pouliquen & Forterre (2002) depth-averaged friction, with the offset Gamma of Forterre &
Pouliquen (2003): h_stop(theta) = L (mu2 - tan theta) / (tan theta - mu1) (L = L_d d, m), and the
steady uniform Froude number u / sqrt(g h cos theta) = beta h / h_stop(theta) - Gamma.
"""

from __future__ import annotations

import math

import numpy as np

KAPPA = (3.0 / 20.0) ** 1.5  # (3/20)^(3/2) = 0.05809


def bagnold_coefficient(rho: float, g: float, theta_deg: float, stiffness: float) -> float:
    """A (m^-1/2 s^-1) of the micropolar Bagnold profile."""
    return math.sqrt(rho * g * math.sin(math.radians(theta_deg)) / (KAPPA * stiffness))


def bagnold_velocity(y, h: float, coefficient: float, u_base: float = 0.0) -> np.ndarray:
    """u(y) = u_b + (2/3) A [h^(3/2) - (h - y)^(3/2)] (m s-1)."""
    y = np.asarray(y, dtype=float)
    return u_base + (2.0 / 3.0) * coefficient * (h**1.5 - np.clip(h - y, 0.0, None) ** 1.5)


def bagnold_shear_rate(y, h: float, coefficient: float) -> np.ndarray:
    """u'(y) = A sqrt(h - y) (s-1)."""
    return coefficient * np.sqrt(np.clip(h - np.asarray(y, dtype=float), 0.0, None))


def h_stop(theta_deg: float, mu1: float, mu2: float, length: float) -> float:
    """Thickness (m) below which a layer stops on theta: tan theta = mu1 + (mu2 - mu1)/(h/L + 1);
    inf where tan theta <= mu1, 0 where tan theta >= mu2."""
    t = math.tan(math.radians(theta_deg))
    if t <= mu1:
        return math.inf
    if t >= mu2:
        return 0.0
    return length * (mu2 - t) / (t - mu1)


def pf_steady_froude(theta_deg: float, h: float, mu1: float, mu2: float, length: float, beta: float,
                     gamma: float = 0.0) -> float:
    """Steady uniform Froude number beta h / h_stop(theta) - Gamma (the dynamic branch, valid
    where it is >= beta)."""
    hs = h_stop(theta_deg, mu1, mu2, length)
    return beta * h / hs - gamma
