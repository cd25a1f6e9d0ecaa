"""Misfits of a runout against observations, as residual vectors (the objective is their sum of squares).

Gauge series: for gauge g with observed rows (t_k, h_k, w_k) and simulated thickness h_sim
(runout.nc ``gauge_thickness``, linearly interpolated onto t_k):

    r_k = sqrt(W_h w_k / n_g) (h_sim(t_k) - h_k) / max_k h_k          (thickness, n_g rows)
    r_g = sqrt(W_a) (t_a,sim - t_a,obs) / t_a,obs                      (arrival)

t_a is the first crossing of ``threshold`` (linear between outputs); a run that never
arrives counts its last output time plus t_a,obs. W_h and W_a are the weights of thickness
and arrival; every gauge weighs alike whatever its number of rows. Basal pore pressure, at
the n_p rows that have one (``pore_pressure_kpa``), against runout.nc ``gauge_pore_pressure``:

    r_k = sqrt(W_p w_k / n_p) (p_sim(t_k) - p_k) / max_k |p_k|                (W_p: weights.pore_pressure)

Inundated area (after AvaFrame's AIMEC, Fischer et al. 2015, which scores a simulated against
a reference area by true-positive, false-positive and false-negative areas): simulated
inundation = ``peak_flow_thickness`` > threshold; with TP, FP, FN the areas (m2) and
A = TP + FN the observed area,

    r = sqrt(W_area) [sqrt(FP / A), sqrt(FN / A)],  so  S = W_area (FP + FN) / A.
"""

from __future__ import annotations

import math

import numpy as np

from dfpipe.calibrate.observations import GaugeSeries


def crossing_time(t: np.ndarray, h: np.ndarray, threshold: float) -> float:
    """First time h passes the threshold, linear between samples (NaN if never)."""
    above = np.nonzero(np.asarray(h) > threshold)[0]
    if above.size == 0:
        return math.nan
    k = int(above[0])
    if k == 0:
        return float(t[0])
    f = (threshold - h[k - 1]) / (h[k] - h[k - 1])
    return float(t[k - 1] + f * (t[k] - t[k - 1]))


def gauge_residuals(t_sim: np.ndarray, h_sim: dict[str, np.ndarray], obs: dict[str, GaugeSeries],
                    w_thickness: float = 1.0, w_arrival: float = 1.0, threshold: float = 0.01,
                    p_sim: dict[str, np.ndarray] | None = None, w_pore_pressure: float = 1.0) -> np.ndarray:
    out = []
    for g, o in obs.items():
        if o.pore_pressure is not None and w_pore_pressure > 0 and p_sim is not None:
            has = np.isfinite(o.pore_pressure)
            if has.any():
                po, tp, wp = o.pore_pressure[has], o.time[has], o.weight[has]
                pmax = float(np.max(np.abs(po))) or 1.0
                ps = np.asarray(p_sim[g], dtype=float)
                pi = np.interp(tp, t_sim, ps, left=0.0, right=float(ps[-1]))
                out.append(np.sqrt(w_pore_pressure * wp / po.size) * (pi - po) / pmax)
        hs = np.asarray(h_sim[g], dtype=float)
        hmax = float(o.thickness.max()) or 1.0
        if w_thickness > 0:
            hi = np.interp(o.time, t_sim, hs, left=0.0, right=float(hs[-1]))
            out.append(np.sqrt(w_thickness * o.weight / o.time.size) * (hi - o.thickness) / hmax)
        if w_arrival > 0:
            ta_obs = crossing_time(o.time, o.thickness, threshold)
            if math.isfinite(ta_obs) and ta_obs > 0:
                ta = crossing_time(t_sim, hs, threshold)
                if not math.isfinite(ta):
                    ta = float(t_sim[-1]) + ta_obs
                out.append(np.array([math.sqrt(w_arrival) * (ta - ta_obs) / ta_obs]))
    return np.concatenate(out) if out else np.zeros(0)


def area_scores(peak_thickness: np.ndarray, observed: np.ndarray, cell_area: float,
                threshold: float = 0.01) -> dict:
    """TP, FP, FN areas (m2) of the simulated inundation against the observed mask."""
    sim = np.nan_to_num(peak_thickness, nan=0.0) > threshold
    tp = float(np.sum(sim & observed)) * cell_area
    fp = float(np.sum(sim & ~observed)) * cell_area
    fn = float(np.sum(~sim & observed)) * cell_area
    return {"tp_m2": tp, "fp_m2": fp, "fn_m2": fn}


def area_residuals(scores: dict, w_area: float = 1.0) -> np.ndarray:
    a = scores["tp_m2"] + scores["fn_m2"]
    return math.sqrt(w_area) * np.sqrt(np.array([scores["fp_m2"], scores["fn_m2"]]) / a)
