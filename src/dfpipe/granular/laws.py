"""Fitted granular friction laws and the friction-law parameter file the runout reads.

mu(I) (Jop, Forterre & Pouliquen 2006; GDR MiDi 2004):
    mu(I) = mu_s + (mu_2 - mu_s) / (I_0 / I + 1),   I = gamma_dot d / sqrt(P / rho_s).

Pouliquen's flow rule (Pouliquen 1999; offset Gamma of Forterre & Pouliquen 2003):
    Fr = u / sqrt(g h cos(theta)) = beta h / h_stop(theta) - Gamma,
    tan(theta) = mu_1 + (mu_2 - mu_1) / (1 + h_stop / (L d))     (mu_i = tan(theta_i)).
Pouliquen (1999) wrote Fr with sqrt(g h); the depth-averaged runout uses the bed-normal gravity,
so Fr here is u / sqrt(g h cos(theta)) throughout (beta of sqrt(g h) = this beta / sqrt(cos theta)
at each angle). Flow data (theta, h, u) fix only beta / L: the flow rule needs (theta, h_stop)
data beside them, fitted jointly (``fit_flow_rule``).

Uncertainties: least squares (scipy.optimize.least_squares) with the covariance
s^2 (J^T J)^-1 (s^2 the residual variance, n - p degrees of freedom) and two-sided Student-t
intervals at the requested confidence.

The parameter file (YAML, ``write_parameter_file`` / ``read_parameter_file``; docs/granular.md):

    format: dfpipe-granular-friction
    version: 1
    pouliquen_forterre:            # the runout's friction.model pouliquen_forterre (granular_from)
      mu1:  {value, stderr, interval, units: "-", meaning}   tan(theta_1), h_stop -> infinity
      mu2:  {...}                  tan(theta_2), h_stop -> 0
      mu3:  {...}                  tan(theta_3), start friction at h -> infinity (optional; = mu1)
      beta: {...}                  flow-rule slope (-)
      L:    {...}                  h_stop length in grain diameters (-)
      d:    {value, units: m}      grain diameter
      length: {value, units: m}    L d, the length the runout uses
      froude_offset: {...}         Gamma (-), 0 unless fitted
      exponent: {value}            gamma of the weakening blend for Fr < beta (P&F 2002: 1e-3)
    mu_of_i:                       optional: mu_s, mu_2, I_0 with the same entries
    provenance: {created_utc, software, method, confidence, data, n_points, rms_residual, note}

Only ``value`` is read by the runout; the other entries document the fit.
"""

from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, stats

from dfpipe.errors import InputError

FORMAT, VERSION = "dfpipe-granular-friction", 1
PF_EXPONENT = 1e-3  # Pouliquen & Forterre (2002)

MEANINGS = {
    "mu1": ("-", "tan(theta_1): friction of thick layers (h_stop -> infinity)"),
    "mu2": ("-", "tan(theta_2): friction of thin layers (h_stop -> 0)"),
    "mu3": ("-", "tan(theta_3): start (static) friction of thick layers"),
    "beta": ("-", "slope of the flow rule Fr = beta h / h_stop - Gamma, Fr = u / sqrt(g h cos theta)"),
    "L": ("-", "h_stop length scale in grain diameters: tan theta = mu1 + (mu2 - mu1) / (1 + h_stop / (L d))"),
    "d": ("m", "grain diameter"),
    "length": ("m", "L d, the length scale the runout uses"),
    "froude_offset": ("-", "Gamma of Forterre & Pouliquen (2003), 0 for Pouliquen (1999)"),
    "exponent": ("-", "gamma of the blend mu = (Fr/beta)^gamma (mu_dyn(h, beta) - mu_start(h)) + mu_start(h), Fr < beta"),
    "mu_s": ("-", "mu(I) at I -> 0"),
    "mu_2": ("-", "mu(I) at I -> infinity"),
    "I_0": ("-", "inertial number of the mid-way friction (mu_s + mu_2) / 2"),
}


@dataclass
class Fit:
    """Fitted parameters (dict name -> value), their covariance in the order of ``names``,
    the residuals, the degrees of freedom and the fitted data's description."""

    names: tuple[str, ...]
    values: np.ndarray
    cov: np.ndarray
    residuals: np.ndarray
    dof: int
    fixed: dict = field(default_factory=dict)

    @property
    def params(self) -> dict:
        return {**dict(zip(self.names, (float(v) for v in self.values))), **self.fixed}

    @property
    def stderr(self) -> dict:
        return dict(zip(self.names, (float(math.sqrt(max(v, 0.0))) for v in np.diag(self.cov))))

    def intervals(self, confidence: float = 0.95) -> dict:
        t = float(stats.t.ppf(0.5 + confidence / 2.0, max(self.dof, 1)))
        return {k: (float(v) - t * self.stderr[k], float(v) + t * self.stderr[k]) for k, v in zip(self.names, self.values)}

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.residuals**2)))


def mu_of_i(inertial, mu_s: float, mu_2: float, i_0: float):
    """mu(I) = mu_s + (mu_2 - mu_s) / (I_0 / I + 1) = mu_s + (mu_2 - mu_s) I / (I_0 + I)."""
    i = np.asarray(inertial, dtype=float)
    return mu_s + (mu_2 - mu_s) * i / (i_0 + i)


def h_stop(theta_deg, mu1: float, mu2: float, length: float):
    """h_stop(theta) (units of ``length``): L (mu2 - tan theta) / (tan theta - mu1), inf at
    tan theta <= mu1, 0 at tan theta >= mu2."""
    t = np.tan(np.radians(np.asarray(theta_deg, dtype=float)))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = length * (mu2 - t) / (t - mu1)
    return np.where(t <= mu1, np.inf, np.where(t >= mu2, 0.0, out))


def tan_theta_of_h_stop(hs, mu1: float, mu2: float, length: float):
    """tan(theta) = mu1 + (mu2 - mu1) / (1 + h_stop / length)."""
    return mu1 + (mu2 - mu1) / (1.0 + np.asarray(hs, dtype=float) / length)


def froude(theta_deg, h, u, g: float = 9.81):
    """Fr = u / sqrt(g h cos(theta))."""
    return np.asarray(u, float) / np.sqrt(g * np.asarray(h, float) * np.cos(np.radians(np.asarray(theta_deg, float))))


def flow_rule_speed(theta_deg, h, mu1, mu2, length, beta, gamma=0.0, g=9.81):
    """u = sqrt(g h cos theta) (beta h / h_stop(theta) - Gamma) (m s-1), 0 where it is negative."""
    h = np.asarray(h, float)
    fr = beta * h / h_stop(theta_deg, mu1, mu2, length) - gamma
    return np.maximum(fr, 0.0) * np.sqrt(g * h * np.cos(np.radians(np.asarray(theta_deg, float))))


def _arrays(names, *cols):
    out = []
    n = None
    for name, c in zip(names, cols):
        a = np.asarray(c, dtype=float).ravel()
        if a.size == 0 or not np.all(np.isfinite(a)):
            raise InputError("needs finite values", key=name)
        if n is not None and a.size != n:
            raise InputError(f"has {a.size} values, {names[0]} has {n}", key=name)
        n = a.size
        out.append(a)
    return out


def _finish(res, names, n, fixed=None) -> Fit:
    if not res.success:
        raise InputError(f"least squares did not converge ({res.message})", key=names[0])
    dof = n - len(names)
    if dof < 1:
        raise InputError(f"needs more than {len(names)} points, got {n}", key=names[0])
    s2 = float(np.sum(res.fun**2)) / dof
    jtj = res.jac.T @ res.jac
    try:
        cov = np.linalg.inv(jtj) * s2
    except np.linalg.LinAlgError:
        raise InputError("parameters not identifiable from these data (singular J^T J)", key=names[0]) from None
    return Fit(tuple(names), np.asarray(res.x, float), cov, np.asarray(res.fun, float), dof, dict(fixed or {}))


def fit_mu_of_i(inertial, mu, guess: tuple[float, float, float] | None = None) -> Fit:
    """Fit (mu_s, mu_2, I_0) of mu(I) to (I, mu) data; residuals in mu."""
    i, m = _arrays(("I", "mu"), inertial, mu)
    if np.any(i <= 0):
        raise InputError("inertial numbers must be > 0", key="I")
    if guess is None:
        guess = (float(m.min()), float(m.max()) + 0.05, float(np.median(i)))
    res = optimize.least_squares(lambda p: mu_of_i(i, *p) - m, guess, bounds=([0, 0, 1e-12], [np.inf, np.inf, np.inf]),
                                 x_scale="jac", xtol=1e-14, ftol=1e-14, gtol=1e-14)
    return _finish(res, ("mu_s", "mu_2", "I_0"), i.size)


def fit_h_stop(theta_deg, hs, d: float, guess: tuple[float, float, float] | None = None) -> Fit:
    """Fit (mu1, mu2, L) of tan theta = mu1 + (mu2 - mu1)/(1 + h_stop/(L d)) to (theta, h_stop)
    data (h_stop in m, d in m); residuals in tan theta."""
    th, h = _arrays(("theta_deg", "h_stop"), theta_deg, hs)
    _positive(d, "d")
    if np.any(h <= 0):
        raise InputError("h_stop must be > 0", key="h_stop")
    t = np.tan(np.radians(th))
    if guess is None:
        guess = (float(t.min()) - 0.01, float(t.max()) + 0.05, float(np.median(h)) / d)
    res = optimize.least_squares(lambda p: tan_theta_of_h_stop(h, p[0], p[1], p[2] * d) - t, guess,
                                 bounds=([0, 0, 1e-9], [np.inf, np.inf, np.inf]), x_scale="jac",
                                 xtol=1e-14, ftol=1e-14, gtol=1e-14)
    return _finish(res, ("mu1", "mu2", "L"), th.size)


def fit_flow_rule(theta_deg, h, u, theta_stop_deg, hs, d: float, g: float = 9.81, fit_offset: bool = False,
                  sigma_fr: float | None = None, sigma_tan: float | None = None) -> Fit:
    """Joint fit of (mu1, mu2, L, beta[, Gamma]) to flow data (theta, h, u) and stopping data
    (theta_stop, h_stop): residuals (Fr_obs - Fr(theta, h)) / sigma_fr and
    (tan theta_stop - tan theta(h_stop)) / sigma_tan. The sigmas default to the residual scatter of
    the two separate fits (h_stop alone, then beta[, Gamma] at that h_stop), so each data set
    weighs by its own noise; the covariance is then (J^T J)^-1 times the reduced chi-square."""
    th, hh, uu = _arrays(("theta_deg", "h", "u"), theta_deg, h, u)
    ts, hs_ = _arrays(("theta_stop_deg", "h_stop"), theta_stop_deg, hs)
    _positive(d, "d")
    _positive(g, "g")
    if np.any(hh <= 0):
        raise InputError("flow depths must be > 0", key="h")
    fr = froude(th, hh, uu, g)
    stop = fit_h_stop(ts, hs_, d)
    mu1, mu2, el = stop.values
    x = hh / h_stop(th, mu1, mu2, el * d)
    if not np.all(np.isfinite(x) & (x > 0)):
        raise InputError("a flow angle lies outside (theta_1, theta_2) of the h_stop fit", key="theta_deg")
    design = np.column_stack([x, -np.ones_like(x)]) if fit_offset else x[:, None]
    coef, *_ = np.linalg.lstsq(design, fr, rcond=None)
    r_fr = fr - design @ coef
    dof_fr = max(fr.size - design.shape[1], 1)
    s_fr = sigma_fr or max(float(np.sqrt(np.sum(r_fr**2) / dof_fr)), 1e-12)
    s_tan = sigma_tan or max(float(np.sqrt(np.sum(stop.residuals**2) / stop.dof)), 1e-12)
    tan_s = np.tan(np.radians(ts))

    def resid(p):
        m1, m2, ll, b = p[:4]
        gam = p[4] if fit_offset else 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            f = b * hh * (np.tan(np.radians(th)) - m1) / (ll * d * (m2 - np.tan(np.radians(th)))) - gam
        return np.concatenate([(fr - f) / s_fr, (tan_s - tan_theta_of_h_stop(hs_, m1, m2, ll * d)) / s_tan])

    p0 = [mu1, mu2, el, *coef]
    lo = [0, 0, 1e-9, 0] + ([-np.inf] if fit_offset else [])
    res = optimize.least_squares(resid, p0, bounds=(lo, [np.inf] * len(p0)), x_scale="jac",
                                 xtol=1e-14, ftol=1e-14, gtol=1e-14)
    names = ("mu1", "mu2", "L", "beta") + (("froude_offset",) if fit_offset else ())
    out = _finish(res, names, th.size + ts.size, fixed={} if fit_offset else {"froude_offset": 0.0})
    out.fixed["sigma_fr"], out.fixed["sigma_tan"] = s_fr, s_tan
    return out


def fit_start_friction(theta_deg, h_start, mu1: float, mu2: float, length: float) -> Fit:
    """mu3 from (theta, h_start) data at fixed mu2 - mu1 and L (Pouliquen & Forterre 2002:
    tan theta = mu3 + (mu2 - mu1)/(1 + h_start/L)); residuals in tan theta."""
    th, hs = _arrays(("theta_deg", "h_start"), theta_deg, h_start)
    t = np.tan(np.radians(th))
    y = t - (mu2 - mu1) / (1.0 + hs / length)
    res = optimize.least_squares(lambda p: p[0] + 0.0 * y - y, [float(y.mean())])
    return _finish(res, ("mu3",), th.size)


def _positive(v, key):
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise InputError("not a number", key=key) from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"must be a finite value > 0, got {v}", key=key)


# -- the parameter file ---------------------------------------------------------------------------

def _entry(name, value, fit: Fit | None, confidence):
    units, meaning = MEANINGS[name]
    e = {"value": float(value), "units": units, "meaning": meaning}
    if fit is not None and name in fit.names:
        e["stderr"] = fit.stderr[name]
        e["interval"] = [float(v) for v in fit.intervals(confidence)[name]]
        e["confidence"] = confidence
    return e


def parameter_document(flow: Fit | dict, d: float, mu3: Fit | float | None = None, mu_i: Fit | None = None,
                       exponent: float = PF_EXPONENT, confidence: float = 0.95, data: list[str] | None = None,
                       note: str = "") -> dict:
    """The parameter file as a mapping. flow: a ``fit_flow_rule`` Fit, or a dict with mu1, mu2, L,
    beta[, froude_offset] (e.g. published values); d: grain diameter (m); mu3: fitted or given
    start friction (default mu1: no hysteresis)."""
    _positive(d, "d")
    p = flow.params if isinstance(flow, Fit) else dict(flow)
    fit = flow if isinstance(flow, Fit) else None
    for k in ("mu1", "mu2", "L", "beta"):
        if k not in p:
            raise InputError("missing", key=f"pouliquen_forterre.{k}")
    p.setdefault("froude_offset", 0.0)
    m3 = mu3.params["mu3"] if isinstance(mu3, Fit) else (p["mu1"] if mu3 is None else float(mu3))
    pf = {k: _entry(k, p[k], fit, confidence) for k in ("mu1", "mu2")}
    pf["mu3"] = _entry("mu3", m3, mu3 if isinstance(mu3, Fit) else None, confidence)
    for k in ("beta", "L"):
        pf[k] = _entry(k, p[k], fit, confidence)
    pf["d"] = _entry("d", d, None, confidence)
    pf["length"] = _entry("length", p["L"] * d, None, confidence)
    pf["froude_offset"] = _entry("froude_offset", p["froude_offset"], fit, confidence)
    pf["exponent"] = _entry("exponent", exponent, None, confidence)
    doc = {"format": FORMAT, "version": VERSION, "pouliquen_forterre": pf}
    if mu_i is not None:
        doc["mu_of_i"] = {k: _entry(k, mu_i.params[k], mu_i, confidence) for k in ("mu_s", "mu_2", "I_0")}
    from dfpipe import __version__

    doc["provenance"] = {
        "created_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "software": f"dfpipe {__version__} (dfpipe.granular.laws)",
        "method": ("joint least squares of the flow rule and h_stop(theta)" if fit else "given values")
        + "; Fr = u / sqrt(g h cos theta)",
        "confidence": confidence,
        "data": list(data or []),
        "n_points": int(fit.residuals.size) if fit else 0,
        "rms_residual": fit.rms if fit else None,
        "note": note,
    }
    validate_document(doc, "<document>")
    return doc


def write_parameter_file(path, doc: dict) -> None:
    import yaml

    from dfpipe.io.atomic import write_text_atomic

    validate_document(doc, str(path))
    write_text_atomic(path, yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))


def validate_document(doc, file: str) -> dict:
    """Check the format, version and the pouliquen_forterre values (finite; 0 <= mu1 < mu2,
    mu3 >= mu1, beta > 0, L > 0, d > 0, exponent > 0); returns the values by key."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"not a granular friction-law file (format: {FORMAT})", file=file, key="format")
    if doc.get("version") != VERSION:
        raise InputError(f"unsupported version {doc.get('version')!r} (reads {VERSION})", file=file, key="version")
    pf = doc.get("pouliquen_forterre")
    if not isinstance(pf, dict):
        raise InputError("needs a mapping", file=file, key="pouliquen_forterre")
    v = {}
    for k in ("mu1", "mu2", "mu3", "beta", "L", "d", "length", "froude_offset", "exponent"):
        e = pf.get(k)
        if not isinstance(e, dict) or "value" not in e:
            raise InputError("needs a mapping with 'value'", file=file, key=f"pouliquen_forterre.{k}")
        try:
            v[k] = float(e["value"])
        except (TypeError, ValueError):
            raise InputError("not a number", file=file, key=f"pouliquen_forterre.{k}.value") from None
        if not math.isfinite(v[k]):
            raise InputError("must be finite", file=file, key=f"pouliquen_forterre.{k}.value")
    checks = (("mu1", v["mu1"] >= 0), ("mu2", v["mu2"] > v["mu1"]), ("mu3", v["mu3"] >= v["mu1"]),
              ("beta", v["beta"] > 0), ("L", v["L"] > 0), ("d", v["d"] > 0), ("exponent", v["exponent"] > 0),
              ("length", abs(v["length"] - v["L"] * v["d"]) <= 1e-9 * v["length"]))
    for k, ok in checks:
        if not ok:
            raise InputError("out of range (0 <= mu1 < mu2, mu3 >= mu1, beta, L, d, exponent > 0, length = L d)",
                             file=file, key=f"pouliquen_forterre.{k}.value")
    return v


def read_parameter_file(path) -> dict:
    """The validated values of a parameter file: mu1, mu2, mu3, beta, L, d, length (m),
    froude_offset, exponent."""
    from dfpipe.scene import read_yaml

    return validate_document(read_yaml(path), str(path))
