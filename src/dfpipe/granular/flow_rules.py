"""Fits of DEM chute profiles to the Bagnold velocity profile (Silbert et al. 2001).

Silbert, Ertas, Grest, Halsey, Levine & Plimpton (2001, Phys. Rev. E 64, 051302): steady dense flow
down a rough incline has a Bagnold profile

    u(y) = u_b + (2/3) A [H^(3/2) - (H - (y - y_b))^(3/2)],   y_b <= y <= y_b + H,

(shear rate proportional to sqrt(H - y)), with H the flow thickness above the base y_b and u_b the
velocity at the base. The mu(I) and Pouliquen (1999) flow-rule fits live in ``granular.laws``.
"""

from __future__ import annotations

import numpy as np


def bagnold(y, u_b: float, a_coef: float, height: float, y_base: float = 0.0):
    """The Bagnold profile at heights y (clipped to the layer)."""
    z = np.clip(np.asarray(y, dtype=float) - y_base, 0.0, height)
    return u_b + 2.0 / 3.0 * a_coef * (height**1.5 - (height - z) ** 1.5)


def bagnold_fit(y, u, height: float, y_base: float = 0.0, exclude_base: float = 0.0, exclude_top: float = 0.0):
    """Least-squares (u_b, A) at a given thickness H (the profile is linear in both); points within
    exclude_base of the base and exclude_top of the surface are left out (the base layer and the
    dilute top). Returns dict(u_b, A, rms, rms_rel, points)."""
    y = np.asarray(y, dtype=float)
    u = np.asarray(u, dtype=float)
    z = y - y_base
    keep = (z >= exclude_base) & (z <= height - exclude_top)
    if keep.sum() < 3:
        raise ValueError("fewer than 3 points inside the fitted range")
    basis = 2.0 / 3.0 * (height**1.5 - (height - z[keep]) ** 1.5)
    mat = np.column_stack([np.ones(keep.sum()), basis])
    (u_b, a_coef), *_ = np.linalg.lstsq(mat, u[keep], rcond=None)
    resid = u[keep] - mat @ [u_b, a_coef]
    rms = float(np.sqrt(np.mean(resid**2)))
    return {"u_b": float(u_b), "A": float(a_coef), "rms": rms,
            "rms_rel": rms / max(float(np.max(np.abs(u[keep]))), 1e-300), "points": int(keep.sum())}
