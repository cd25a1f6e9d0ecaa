"""Robust least-squares fits of flow-curve models.

Recipe (after rheofit's fit core, see docs/rheology.md): relative residuals
(pred - y) / y so every decade of stress counts equally; positive parameters that
span decades are fitted as log10; bounds in physical units; several starts (a
physics-informed guess, parameters of the nested parent model and scrambled
Sobol points) each polished by ``scipy.optimize.least_squares`` (trust region
reflective); standard errors from the SVD of the Jacobian at the optimum.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from dfpipe.errors import SolverError
from dfpipe.rheology.models import MODELS, Model

COND_LIMIT = 1e8  # Jacobian condition number above which a fit is flagged
REL_SE_LIMIT = 1.0  # relative standard error above which a fit is flagged


@dataclass
class FitResult:
    model: str
    conversion: str
    names: list[str]
    units: list[str]
    params: np.ndarray
    se: np.ndarray
    r2: float
    rel_rms: float
    aicc: float
    cond: float
    n_points: int
    ill_conditioned: bool
    at_bound: bool
    notes: list[str] = field(default_factory=list)
    rank: int = 0

    def value(self, name: str) -> float:
        return float(self.params[self.names.index(name)]) if name in self.names else float("nan")

    def yield_stress(self) -> float:
        return MODELS[self.model].yield_stress(self.params)


def _to_z(model: Model, p: np.ndarray) -> np.ndarray:
    return np.array([math.log10(v) if q.log else v for q, v in zip(model.parameters, p)])


def _from_z(model: Model, z: np.ndarray) -> np.ndarray:
    return np.array([10.0**v if q.log else v for q, v in zip(model.parameters, z)])


def _bounds_z(model: Model) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([math.log10(q.lower) if q.log else q.lower for q in model.parameters])
    hi = np.array([math.log10(q.upper) if q.log else q.upper for q in model.parameters])
    return lo, hi


def guesses(model: Model, rate: np.ndarray, stress: np.ndarray) -> list[np.ndarray]:
    """Physics-informed starting points from a flow curve (rate s-1, stress Pa)."""
    tmin = float(stress.min())
    if model.name == "power_law":
        n, lk = np.polyfit(np.log(rate), np.log(stress), 1)
        return [np.array([math.exp(lk), n])]
    if model.name == "bingham":
        slope, icpt = np.polyfit(rate, stress, 1)
        slope = max(slope, 1e-3 * stress.mean() / rate.mean())
        return [np.array([min(max(icpt, 0.01 * tmin), 0.95 * tmin), slope])]
    if model.name == "casson":
        slope, icpt = np.polyfit(np.sqrt(rate), np.sqrt(stress), 1)
        icpt = min(max(icpt, 0.1 * math.sqrt(tmin)), 0.97 * math.sqrt(tmin))
        return [np.array([icpt**2, max(slope, 1e-3) ** 2])]
    out = []
    for frac in (0.5, 0.9):  # HB: log-log line through tau - frac * tau_min
        ty = frac * tmin
        n, lk = np.polyfit(np.log(rate), np.log(stress - ty), 1)
        out.append(np.array([ty, math.exp(lk), min(max(n, 0.1), 1.9)]))
    return out


def nested_seeds(model: Model, parents: dict[str, FitResult], tau_floor: float) -> list[np.ndarray]:
    """Starts taken from simpler fits: HB from Bingham (n = 1) and power law (tau_y ~ 0); Casson from Bingham."""
    seeds = []
    b, pl = parents.get("bingham"), parents.get("power_law")
    if model.name == "herschel_bulkley":
        if b is not None:
            seeds.append(np.array([b.params[0], b.params[1], 1.0]))
        if pl is not None:
            seeds.append(np.array([tau_floor, pl.params[0], pl.params[1]]))
    if model.name == "casson" and b is not None:
        seeds.append(np.array([0.8 * b.params[0], b.params[1]]))
    return seeds


def _clip_start(model: Model, p: np.ndarray) -> np.ndarray:
    lo, hi = _bounds_z(model)
    z = _to_z(model, np.maximum(p, 1e-300))
    return np.clip(z, lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo))


def fit(
    model: Model,
    predict: Callable[[np.ndarray], np.ndarray],
    y: np.ndarray,
    starts: Sequence[np.ndarray],
    conversion: str,
    n_random: int = 8,
    seed: int = 0,
) -> FitResult:
    """Fit ``predict(params) ~ y`` (stress, Pa) from several starts; keep the lowest cost."""
    lo, hi = _bounds_z(model)
    y = np.asarray(y, dtype=float)

    def residual(z):
        pred = predict(_from_z(model, z))
        r = (pred - y) / y
        return np.where(np.isfinite(r), r, 1e6)

    z_starts = [_clip_start(model, s) for s in starts if np.all(np.isfinite(s))]
    if n_random and z_starts:
        centre = z_starts[0]
        half = np.array([1.5 if q.log else 0.6 for q in model.parameters])
        box_lo, box_hi = np.maximum(centre - half, lo), np.minimum(centre + half, hi)
        m = max(0, math.ceil(math.log2(n_random)))  # a power of two keeps the balance properties
        sob = qmc.Sobol(len(lo), scramble=True, seed=seed).random_base2(m)[:n_random]
        z_starts += list(qmc.scale(sob, box_lo, box_hi))
    best = None
    for z0 in z_starts:
        sol = least_squares(residual, z0, bounds=(lo, hi), method="trf", x_scale="jac",
                            ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=300)
        if best is None or sol.cost < best.cost:
            best = sol
    if best is None:
        raise SolverError(f"{model.name} fit ({conversion}): no finite starting point")
    best = least_squares(residual, best.x, bounds=(lo, hi), method="trf", x_scale="jac",
                         ftol=1e-14, xtol=1e-14, gtol=1e-14, max_nfev=2000)
    return _summarise(model, best, predict, y, conversion, lo, hi)


def _summarise(model, sol, predict, y, conversion, lo, hi) -> FitResult:
    p = _from_z(model, sol.x)
    pred = predict(p)
    if not np.all(np.isfinite(pred)) or not np.all(np.isfinite(p)):
        raise SolverError(f"{model.name} fit ({conversion}): non-finite parameters or prediction")
    n_pts, k = y.size, p.size
    rel = (pred - y) / y
    ssr_rel = float(rel @ rel)
    dof = n_pts - k
    s2 = ssr_rel / dof if dof > 0 else float("nan")
    sv, vt = np.linalg.svd(sol.jac, full_matrices=False)[1:]
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    with np.errstate(divide="ignore", invalid="ignore"):
        cov_z = (vt.T / sv**2) @ vt * s2
    se_z = np.sqrt(np.abs(np.diag(cov_z)))
    se = np.array([v * math.log(10.0) * s if q.log else s for q, v, s in zip(model.parameters, p, se_z)])
    span = hi - lo
    at_bound = bool(np.any((sol.x - lo < 1e-4 * span) | (hi - sol.x < 1e-4 * span)))
    notes = []
    with np.errstate(divide="ignore", invalid="ignore"):
        rel_se = np.abs(se / p)
    if cond > COND_LIMIT:
        notes.append(f"Jacobian condition number {cond:.3g} > {COND_LIMIT:.0e}")
    if not np.all(np.isfinite(rel_se)) or np.any(rel_se > REL_SE_LIMIT):
        notes.append("relative standard error > 100 %")
    if at_bound:
        notes.append("a parameter is at its bound (its standard error is meaningless)")
    if dof <= 0:
        notes.append("no residual degrees of freedom")
    ss_tot = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float(((pred - y) ** 2).sum()) / ss_tot if ss_tot > 0 else float("nan")
    aicc = (n_pts * math.log(max(ssr_rel, 1e-300) / n_pts) + 2 * k + 2 * k * (k + 1) / (n_pts - k - 1)
            if n_pts - k - 1 > 0 else float("inf"))
    return FitResult(
        model=model.name, conversion=conversion, names=model.names,
        units=[q.units for q in model.parameters], params=p, se=se, r2=r2,
        rel_rms=math.sqrt(ssr_rel / n_pts), aicc=aicc, cond=cond, n_points=n_pts,
        ill_conditioned=bool(cond > COND_LIMIT or at_bound or not np.all(np.isfinite(rel_se))
                             or np.any(rel_se > REL_SE_LIMIT)),
        at_bound=at_bound, notes=notes,
    )


def rank(results: list[FitResult]) -> None:
    """Rank models (1 = best) by AICc of the relative residuals; ties keep fewer parameters first."""
    order = sorted(results, key=lambda r: (r.aicc, len(r.params)))
    for i, r in enumerate(order, start=1):
        r.rank = i
