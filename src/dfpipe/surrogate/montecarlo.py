"""Monte Carlo capture rates on the fitted response surfaces.

(tau_B, eta_B) come either from the rheology stage's joint samples (resampled,
so their correlation through C_v is kept) or from independent marginals in the
config; scipy.stats.qmc (scrambled Sobol' or Latin hypercube) supplies the
uniforms. The slope is fixed and every water level sees the same (tau_B, eta_B)
samples (common random numbers), so the levels are compared pairwise.

Capture rates (abstract eqs. 4-5): C_cap = 1 - Q_ov / Q_in and
C_cap^df = 1 - Q_ov^df / Q_in, Q_in the debris inflow volume of the cases.
A surface may predict a negative overflow volume; it is clipped to 0 and the
clipped fraction reported. C_cap < 0 (more material over the crest than debris
came in: displaced water) is kept and its fraction reported.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from scipy import stats
from scipy.stats import qmc

from dfpipe.errors import InputError
from dfpipe.surrogate.surfaces import evaluate

log = logging.getLogger(__name__)

RATES = {"capture_rate": "overflow_volume", "capture_rate_debris": "overflow_volume_debris"}
_KEY = "capture.montecarlo"


def uniforms(n: int, d: int, sampler: str, seed: int) -> np.ndarray:
    """(N, d) quasi-random uniforms in (0, 1); Sobol' takes the next power of two >= n."""
    rng = np.random.default_rng(seed)
    if sampler == "sobol":
        m = int(math.ceil(math.log2(n)))
        u = qmc.Sobol(d, scramble=True, rng=rng).random_base2(m)
    elif sampler == "lhs":
        u = qmc.LatinHypercube(d, scramble=True, rng=rng).random(n)
    else:
        raise InputError(f"unknown sampler '{sampler}'", key=f"{_KEY}.sampler")
    # scrambled points are never exactly 0 or 1, but guard the ppf anyway
    return np.clip(u, 1e-15, 1.0 - 1e-15)


def marginal(spec: dict, key: str, file: str | None = None):
    """The scipy.stats frozen distribution of a config distribution block."""
    kind = spec.get("type")
    need = {"lognormal": ("median", "sigma_log"), "normal": ("mean", "sd"),
            "uniform": ("low", "high"), "loguniform": ("low", "high")}[kind]
    for k in need:
        if k not in spec:
            raise InputError(f"a {kind} distribution needs '{k}'", file=file, key=f"{key}.{k}")
    if kind == "lognormal":
        return stats.lognorm(s=spec["sigma_log"], scale=spec["median"])
    if kind == "normal":
        return stats.norm(loc=spec["mean"], scale=spec["sd"])
    lo, hi = spec["low"], spec["high"]
    if not hi > lo or (kind == "loguniform" and lo <= 0):
        raise InputError(f"needs 0 < low < high (loguniform) or low < high, got {lo}, {hi}", file=file,
                         key=f"{key}.high")
    return stats.uniform(loc=lo, scale=hi - lo) if kind == "uniform" else stats.loguniform(lo, hi)


def sample_marginals(u: np.ndarray, dists: dict, box: dict | None, file: str | None = None):
    """tau_B, eta_B from independent marginals; truncated to the box by inverse CDF if box is given.

    Returns (tau_B, eta_B, probability mass of the untruncated distribution inside the box).
    """
    out, mass = [], 1.0
    for j, f in enumerate(("tau_B", "eta_B")):
        key = f"{_KEY}.distributions.{f}"
        dist = marginal(dists[f], key, file)
        uj = u[:, j]
        if box is not None:
            lo, hi = box[f]
            f_lo, f_hi = float(dist.cdf(lo)), float(dist.cdf(hi))
            if f_hi - f_lo < 1e-12:
                raise InputError(f"the distribution has no mass inside the design box [{lo:g}, {hi:g}]",
                                 file=file, key=key)
            mass *= f_hi - f_lo
            x = np.clip(dist.ppf(f_lo + uj * (f_hi - f_lo)), lo, hi)
        else:
            x = dist.ppf(uj)
        out.append(x)
    return out[0], out[1], mass


def read_parameters(path) -> dict:
    """The rheology stage's parameters.nc: 1-D samples of C_v (-), tau_y (Pa), eta_B (Pa s)."""
    import xarray as xr

    try:
        ds = xr.open_dataset(path)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read as netCDF ({exc})", file=str(path)) from exc
    with ds:
        out = {}
        for name in ("C_v", "tau_y", "eta_B"):
            if name not in ds.variables:
                if name == "C_v":
                    continue  # optional: only used to order the samples
                raise InputError("variable missing", file=str(path), key=name)
            v = np.asarray(ds[name].values, dtype=float).ravel()
            if v.size == 0 or not np.all(np.isfinite(v)):
                raise InputError("empty or non-finite samples", file=str(path), key=name)
            out[name] = v
    if out["tau_y"].size != out["eta_B"].size:
        raise InputError("tau_y and eta_B have different sample counts", file=str(path), key="eta_B")
    for name in ("tau_y", "eta_B"):
        if np.any(out[name] <= 0):
            raise InputError("samples must be > 0", file=str(path), key=name)
    return out


def sample_joint(u: np.ndarray, params: dict, box: dict | None, file: str | None = None):
    """Resample the joint (tau_y, eta_B) samples, keeping their correlation.

    The samples are ordered by C_v (their common driver; by tau_y without it) and
    picked by index floor(u * M), so the quasi-random u stratify along C_v.
    With a box, only samples inside it are kept (conditioning on the box).
    Returns (tau_B, eta_B, fraction of the joint samples inside the box, number of samples used).
    """
    tau, eta = params["tau_y"], params["eta_B"]
    keep = np.ones(tau.size, dtype=bool)
    if box is not None:
        keep = ((tau >= box["tau_B"][0]) & (tau <= box["tau_B"][1])
                & (eta >= box["eta_B"][0]) & (eta <= box["eta_B"][1]))
        if keep.sum() < 2:
            raise InputError(f"only {int(keep.sum())} of {tau.size} rheology samples lie inside the design box "
                             f"tau_B {box['tau_B']}, eta_B {box['eta_B']}", file=file, key="tau_y")
    order_by = params.get("C_v", tau)[keep]
    order = np.argsort(order_by, kind="stable")
    tau_k, eta_k = tau[keep][order], eta[keep][order]
    idx = np.minimum((u[:, 0] * tau_k.size).astype(np.int64), tau_k.size - 1)
    return tau_k[idx], eta_k[idx], float(keep.mean()), int(tau_k.size)


def wilson_interval(k: np.ndarray, n: int, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval of a binomial proportion k/n."""
    z = stats.norm.ppf(0.5 + confidence / 2.0)
    p = np.asarray(k, dtype=float) / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return np.clip(centre - half, 0.0, 1.0), np.clip(centre + half, 0.0, 1.0)


def rate_statistics(c: np.ndarray, quantiles, thresholds, confidence: float, edges, cdf_x,
                    n_eff: int | None = None) -> dict:
    """Mean, sd, quantiles, exceedance P(C >= t) with Wilson CI, histogram and CDF of one sample.

    n_eff: sample size behind the interval (fewer than c.size when c resamples a finite set).
    """
    n = c.size
    srt = np.sort(c)
    k = n - np.searchsorted(srt, np.asarray(thresholds, dtype=float), side="left")
    n_eff = n if n_eff is None else min(n, n_eff)
    lo, hi = wilson_interval(k * (n_eff / n), n_eff, confidence)
    return {
        "mean": float(c.mean()), "std": float(c.std(ddof=1)),
        "quantile": np.quantile(srt, quantiles),
        "exceedance": k / n, "exceedance_ci_low": lo, "exceedance_ci_high": hi,
        "histogram": np.histogram(c, bins=edges)[0],
        "cdf": np.searchsorted(srt, cdf_x, side="right") / n,
        "fraction_below_0": float(np.mean(c < 0.0)), "fraction_above_1": float(np.mean(c > 1.0)),
    }


def check_finding(levels: np.ndarray, rates: np.ndarray, confidence: float, n_eff: int | None = None) -> dict:
    """Does a lower water level give a higher capture rate? Paired differences between adjacent levels.

    rates: (L, N) with the same samples at every level. 'holds' if every adjacent
    pair's mean difference C(h_low) - C(h_high) is positive with its confidence
    interval above 0; 'does not hold' if some pair is significantly negative;
    otherwise 'inconclusive'.
    """
    order = np.argsort(levels)
    if order.size < 2:
        return {"verdict": "not testable (one water level)", "pairs": []}
    z = stats.norm.ppf(0.5 + confidence / 2.0)
    pairs, verdicts = [], []
    for a, b in zip(order[:-1], order[1:]):
        d = rates[a] - rates[b]
        mean = float(d.mean())
        half = float(z * d.std(ddof=1) / math.sqrt(min(d.size, n_eff or d.size)))
        pairs.append({"water_level_low": float(levels[a]), "water_level_high": float(levels[b]),
                      "mean_difference": mean, "ci": [mean - half, mean + half],
                      "fraction_of_samples_higher_at_low_level": float(np.mean(d > 0))})
        verdicts.append("holds" if mean - half > 0 else ("does not hold" if mean + half < 0 else "inconclusive"))
    verdict = ("holds" if all(v == "holds" for v in verdicts)
               else "does not hold" if "does not hold" in verdicts else "inconclusive")
    return {"verdict": verdict, "pairs": pairs}


def check_finding_on_cases(cases: dict) -> dict:
    """The same finding on the simulated cases themselves, without the surface.

    Cases are grouped by (tau_B, eta_B, slope_deg); within a group, each pair of
    adjacent water levels counts as agreeing when the debris capture rate
    1 - V_ov^df / V_in is higher at the lower level.
    """
    groups: dict[tuple, list] = {}
    for i in range(len(cases["tau_B"])):
        key = (cases["tau_B"][i], cases["eta_B"][i], cases["slope_deg"][i])
        c = 1.0 - cases["overflow_volume_debris"][i] / cases["inflow_volume"][i]
        groups.setdefault(key, []).append((cases["water_level"][i], c))
    higher = equal = lower = 0
    for rows in groups.values():
        rows.sort()
        for (_, c_low), (_, c_high) in zip(rows[:-1], rows[1:]):
            if abs(c_low - c_high) <= 1e-12:
                equal += 1
            elif c_low > c_high:
                higher += 1
            else:
                lower += 1
    return {"adjacent_pairs": higher + equal + lower, "higher_at_lower_level": higher, "equal": equal,
            "lower_at_lower_level": lower}


def _edges(values: np.ndarray, bins: int) -> np.ndarray:
    lo, hi = float(np.min(values)), float(np.max(values))
    if hi - lo < 1e-12:
        lo, hi = lo - 0.5e-3, hi + 0.5e-3
    return np.linspace(lo, hi, bins + 1)


def run(surfaces: dict, cfg: dict, parameters: dict | None = None, config_file: str | None = None,
        parameters_file: str | None = None) -> tuple[dict, dict]:
    """Sample the capture rates. Returns (arrays, summary) for :func:`to_dataset` and the YAML summary.

    cfg is the validated capture block.
    """
    mc = cfg["montecarlo"]
    box = surfaces["design_box"] if mc.get("truncate_to_box", True) else None
    levels = np.asarray(mc.get("water_levels") or cfg["design"]["factors"]["water_level"], dtype=float)
    q_in = _inflow(surfaces)
    tau, eta, inside, n_eff, source = _draw(mc, box, parameters, config_file, parameters_file)
    arrays = {"tau_B": tau, "eta_B": eta, "water_level": levels}
    for rate, response in RATES.items():
        q = _overflow(surfaces, response, tau, eta, float(mc["slope_deg"]), levels, cfg, parameters is None,
                      config_file, parameters_file)
        arrays[f"{response}_clipped_fraction"] = np.mean(q < 0.0, axis=1)
        q = np.maximum(q, 0.0)  # a negative overflow volume is a surface artefact
        arrays[response] = q
        arrays[rate] = 1.0 - q / q_in
    meta = {"samples": tau.size, "effective_samples": int(n_eff), "sampler": mc["sampler"], "seed": mc["seed"],
            "slope_deg": float(mc["slope_deg"]), "inflow_volume": q_in, "source": source,
            "truncated_to_box": box is not None, "probability_inside_box": inside,
            "allow_extrapolation": bool(cfg.get("allow_extrapolation", False)),
            "chosen_models": {r: surfaces["responses"][r]["chosen"] for r in RATES.values()},
            "cases_check": check_finding_on_cases(surfaces["cases"]) if "cases" in surfaces else None}
    meta["warnings"] = _skill_warnings(surfaces)
    for w in meta["warnings"]:
        log.warning(w)
    return arrays, _summarise(arrays, cfg, meta)


def _skill_warnings(surfaces: dict, q2_min: float = 0.5) -> list[str]:
    """A chosen surface with little leave-one-out skill makes its capture rates indicative only."""
    out = []
    for response in RATES.values():
        rec = surfaces["responses"][response]
        q2 = rec["models"][rec["chosen"]]["q2"]
        if q2 is None or q2 < q2_min:
            shown = "undefined" if q2 is None else f"{q2:.3g}"
            out.append(f"{response}: the chosen model's leave-one-out Q2 is {shown} (< {q2_min}); the surface "
                       "predicts the cases poorly, so its capture rates are indicative only")
    return out


def _inflow(surfaces: dict) -> float:
    """Q_in: the mean debris inflow volume of the cases."""
    q_in = surfaces["inflow_volume"]["mean"]
    if not q_in > 0:
        raise InputError("the reservoir cases have no debris inflow (inflow_volume <= 0)", key="inflow_volume")
    spread = surfaces["inflow_volume"].get("relative_spread") or 0.0
    if spread > 0.05:
        log.warning("inflow_volume varies by %.1f %% between cases; Q_in is their mean", 100 * spread)
    return q_in


def _draw(mc: dict, box, parameters, config_file, parameters_file):
    """(tau_B, eta_B) samples, probability inside the box, effective sample count, source text."""
    if parameters is not None:
        u = uniforms(mc["samples"], 1, mc["sampler"], mc["seed"])
        # resampling M joint samples carries no more information than M draws: intervals use M
        tau, eta, inside, n_eff = sample_joint(u, parameters, box, parameters_file)
        source = f"joint samples of {parameters_file or 'the rheology parameters'} ({parameters['tau_y'].size})"
    else:
        u = uniforms(mc["samples"], 2, mc["sampler"], mc["seed"])
        tau, eta, inside = sample_marginals(u, mc["distributions"], box, config_file)
        n_eff = tau.size
        source = "independent marginals from capture.montecarlo.distributions"
    if inside < 0.9:
        log.warning("%.1f %% of the (tau_B, eta_B) distribution lies outside the design box and is cut off; "
                    "the capture rates are conditional on the box (widen the design to cover it)", 100 * (1 - inside))
    return tau, eta, inside, n_eff, source


def _overflow(surfaces, response, tau, eta, slope, levels, cfg, from_config, config_file, parameters_file):
    """Surface prediction (water_level, sample); an evaluation outside the box names the config key."""
    keys = {"tau_B": f"{_KEY}.distributions.tau_B" if from_config else "tau_y",
            "eta_B": f"{_KEY}.distributions.eta_B" if from_config else "eta_B",
            "slope_deg": f"{_KEY}.slope_deg", "water_level": f"{_KEY}.water_levels"}
    allow = bool(cfg.get("allow_extrapolation", False))
    q = np.empty((levels.size, tau.size))
    for i, h in enumerate(levels):
        pts = {"tau_B": tau, "eta_B": eta, "slope_deg": np.full(tau.size, slope), "water_level": np.full(tau.size, h)}
        try:
            q[i] = evaluate(surfaces, response, pts, allow, keys=keys,
                            file=config_file if from_config else parameters_file)
        except InputError as exc:
            if exc.key in (keys["slope_deg"], keys["water_level"]):
                raise InputError(exc.message, file=config_file, key=exc.key) from None
            raise
    if not np.all(np.isfinite(q)):
        raise InputError(f"the {response} surface gave non-finite values", key=response)
    return q


def _summarise(arrays: dict, cfg: dict, meta: dict) -> dict:
    levels = arrays["water_level"]
    conf = float(cfg["confidence"])
    summary = {"meta": meta, "quantiles": [float(q) for q in cfg["quantiles"]],
               "thresholds": [float(t) for t in cfg["thresholds"]], "confidence": conf, "rates": {}, "finding": {}}
    for rate, response in RATES.items():
        c = arrays[rate]
        edges = _edges(c, int(cfg["bins"]))
        cdf_x = np.linspace(edges[0], edges[-1], 201)
        per_level = [rate_statistics(c[i], cfg["quantiles"], cfg["thresholds"], conf, edges, cdf_x,
                                     meta["effective_samples"])
                     for i in range(levels.size)]
        arrays[f"{rate}_bin_edges"] = edges
        arrays[f"{rate}_cdf_x"] = cdf_x
        for k in per_level[0]:
            arrays[f"{rate}_{k}"] = np.array([s[k] for s in per_level])
        summary["rates"][rate] = {
            f"{h:g}": {
                "mean": s["mean"], "std": s["std"],
                "quantiles": {f"{q:g}": float(v) for q, v in zip(cfg["quantiles"], s["quantile"])},
                "exceedance": {f"{t:g}": {"p": float(p), "ci": [float(lo), float(hi)]} for t, p, lo, hi in
                               zip(cfg["thresholds"], s["exceedance"], s["exceedance_ci_low"],
                                   s["exceedance_ci_high"])},
                "fraction_below_0": s["fraction_below_0"],
                "overflow_clipped_to_0": float(arrays[f"{response}_clipped_fraction"][i]),
            } for i, (h, s) in enumerate(zip(levels, per_level))}
        summary["finding"][rate] = check_finding(levels, c, conf, meta["effective_samples"])
    debris = summary["finding"]["capture_rate_debris"]["verdict"]
    on_cases = meta.get("cases_check")
    cases_text = "" if not on_cases else (
        f"; on the simulated cases: {on_cases['higher_at_lower_level']} of {on_cases['adjacent_pairs']} adjacent "
        f"water-level pairs higher at the lower level, {on_cases['equal']} equal")
    summary["finding"]["statement"] = ("abstract: the lower the water level, the higher the debris capture rate; "
                                       f"on the Monte Carlo surface results: {debris}{cases_text}. The intervals "
                                       "are Monte Carlo intervals; they leave out the surface's own fit error")
    return summary
