"""The granular stage: one DEM chute run per (base, slope) as chute.nc, and the fit of all runs.

``run_chute(block, base, slope)`` runs ``granular.chute`` with the study's granular block, solves
Kano's micropolar model (``granular.micropolar``) with the run's own T (the ``t_quantile`` of its
per-particle T = E_k / E_r distribution), its flowing depth and bulk density, and returns a CF
dataset (``VARIABLES``): depth profiles of the DEM and the model, the local inertial number and
friction for the mu(I) fit, T's distribution, the kinetic-energy series and the summary numbers as
attributes (``flowing``, ``steady``, ``t96``, errors DEM vs model).

``fit(datasets, block)`` fits mu(I) to the bulk profile points of the flowing runs and Pouliquen's
flow rule (mu1 = mu_s, mu2 = mu_2 of the mu(I) fit; beta / L from the runs' Froude numbers; beta
and L split by the stopping bracket of a stopped slope below a flowing one, else beta given) and
returns the friction-law parameter document (``laws.parameter_document``) with the model-vs-DEM
errors of every run.
"""

from __future__ import annotations

import math

import numpy as np

from dfpipe.errors import InputError
from dfpipe.granular import chute, laws, micropolar
from dfpipe.variables import Var, array

G = chute.G

VARIABLES = {
    "y": Var(("y",), "m", "height above the backstop wall y = 0, normal to the bed"),
    "solid_fraction": Var(("y",), "1", "solid fraction rho / rho_p (coarse-grained, time-averaged)"),
    "u": Var(("y",), "m s-1", "DEM velocity along the slope"),
    "spin": Var(("y",), "s-1", "DEM mass-weighted particle spin about z (negative for a flow shearing in +x)"),
    "granular_temperature": Var(("y",), "m2 s-2", "DEM granular temperature tr(sigma_kin) / (3 rho)"),
    "sigma_xy": Var(("y",), "Pa", "DEM shear stress component (compressive-positive; -sigma_xy is the shear stress)"),
    "sigma_yy": Var(("y",), "Pa", "DEM bed-normal stress (compressive-positive)"),
    "inertial_number": Var(("y",), "1", "local inertial number I = |du/dy| d / sqrt(sigma_yy / rho_p)"),
    "mu_eff": Var(("y",), "1", "local friction -sigma_xy / sigma_yy"),
    "u_model": Var(("y",), "m s-1", "micropolar model velocity at the run's T (NaN outside the flowing layer)",
                   "flowing runs"),
    "spin_model": Var(("y",), "s-1", "micropolar model spin omega at the run's T (NaN outside the flowing layer)",
                      "flowing runs"),
    "u_model_low": Var(("y",), "m s-1", "model velocity at T of the 0.90 quantile (band)", "flowing runs"),
    "u_model_high": Var(("y",), "m s-1", "model velocity at T of the 0.99 quantile (band)", "flowing runs"),
    "u_model_fitted_t": Var(("y",), "m s-1", "micropolar model velocity at the T that gives the DEM's surface speed "
                            "(attribute t_fitted)", "flowing runs"),
    "probability": Var(("probability",), "1", "cumulative probability of the T distribution"),
    "energy_ratio_quantile": Var(("probability",), "1",
                                 "quantile of the per-particle energy ratio T = E_k / E_r over the averaging window"),
    "series_time": Var(("series_time",), "s", "time after the tilt"),
    "kinetic_energy": Var(("series_time",), "J", "kinetic energy of the flowing particles"),
    "u_mean": Var(("series_time",), "m s-1", "mass-mean velocity along the slope of the flowing particles"),
}

SPEC_KEYS = {  # ChuteSpec field -> key of the granular block
    "radius": "particle_radius_m", "radius_spread": "radius_spread", "density": "particle_density_kg_m3",
    "restitution": "restitution", "friction": "friction", "wall_friction": "wall_friction",
    "rolling_friction": "rolling_friction", "stiffness": "stiffness_n_m", "height": "layer_thickness_m",
    "bulk_density": "bulk_density_kg_m3", "settle_time": "settle_time_s", "flow_time": "flow_time_s",
    "average_time": "average_time_s", "sample_interval": "sample_interval_s",
    "cg_width": "coarse_graining_width_m", "grid_step": "grid_step_m", "seed": "seed",
}


def spec_of(block: dict, base: str, slope: float) -> chute.ChuteSpec:
    """The ChuteSpec of one run; a bad combination is an InputError naming the block's key."""
    if base not in ("rough", "smooth"):
        raise InputError(f"base must be 'rough' or 'smooth', got {base!r}", key="granular.bases")
    if not (math.isfinite(slope) and 0 < slope <= 60):
        raise InputError(f"slope must lie in (0, 60] degrees, got {slope}", key="granular.slopes_deg")
    if block["average_time_s"] > block["flow_time_s"]:
        raise InputError(f"{block['average_time_s']} s exceeds flow_time_s = {block['flow_time_s']} s",
                         key="granular.average_time_s")
    if block["sample_interval_s"] > block["average_time_s"]:
        raise InputError("exceeds average_time_s: no sample in the window", key="granular.sample_interval_s")
    a = block["particle_radius_m"]
    if block["layer_thickness_m"] < 4 * a:
        raise InputError(f"{block['layer_thickness_m']} m is under two diameters of particle_radius_m = {a} m",
                         key="granular.layer_thickness_m")
    for k in ("length_m", "width_m"):
        if block["domain"][k] < 6 * a * (1 + block["radius_spread"]):
            raise InputError("the periodic cell must be at least three of the largest diameters across (cell list)", key=f"granular.domain.{k}")
    kw = {f: block[k] for f, k in SPEC_KEYS.items()}
    spec = chute.ChuteSpec(base=base, theta_deg=float(slope), length=block["domain"]["length_m"],
                           width=block["domain"]["width_m"], **kw)
    try:
        spec.check()
    except InputError as exc:
        raise InputError(exc.message, key=_block_key(exc)) from None
    return spec


def _block_key(exc: InputError) -> str:
    key = getattr(exc, "key", None) or ""
    field = key.split(".", 1)[-1]
    return "granular." + SPEC_KEYS.get(field, field)


def _flow_layer(prof: dict, base_top: float) -> tuple[float, np.ndarray]:
    """Top of the flowing layer (solid fraction above half its bulk median) and the mask of the
    profile points between the base top and it."""
    y, phi = prof["y"], prof["solid_fraction"]
    above = y >= base_top
    bulk = phi[above & (phi > 0.1 * phi.max())]
    dense = above & (phi > 0.5 * np.median(bulk))
    top = float(y[dense].max())
    return top, above & (y <= top)


def local_friction(prof: dict, d: float, rho_p: float) -> tuple[np.ndarray, np.ndarray]:
    """(I, mu_eff) at every profile point (NaN where sigma_yy <= 0)."""
    y, u = prof["y"], prof["u"]
    gd = np.abs(np.gradient(u, y))
    syy = prof["sigma_yy"]
    with np.errstate(divide="ignore", invalid="ignore"):
        inertial = np.where(syy > 0, gd * d / np.sqrt(np.maximum(syy, 1e-300) / rho_p), np.nan)
        mu = np.where(syy > 0, -prof["sigma_xy"] / syy, np.nan)
    return inertial, mu


def solve_model(block: dict, base: str, theta: float, h: float, rho: float, t_value: float):
    mp = block["micropolar"]
    mat = micropolar.Material(a=block["particle_radius_m"], rho=rho, mu=block["friction"], e=block["restitution"],
                              T=t_value, rho_p=block["particle_density_kg_m3"], zeta_deg=mp["zeta_deg"],
                              nu_max=mp["nu_max"])
    return micropolar.solve(mat, h, theta, base=base, slip_length=mp["slip_length"] if base == "smooth" else None)


def fitted_t_model(block: dict, base: str, theta: float, h: float, rho: float, yy, u_dem):
    """(T, model u at yy, rms error / max DEM u) for the T at which the model's surface speed is the
    DEM's (bisection in log10 T over [-2, 7]); (NaN, NaN..., NaN) when no T in that range gives it."""
    from scipy.optimize import brentq

    target = float(u_dem[-1])

    def miss(lt):
        return solve_model(block, base, theta, h, rho, 10.0**lt).u[-1] - target

    try:
        lt = brentq(miss, -2.0, 7.0, xtol=1e-4)
    except ValueError:  # no sign change: the model is faster (or slower) than the DEM at every T
        return float("nan"), np.full(len(yy), np.nan), float("nan")
    m = solve_model(block, base, theta, h, rho, 10.0**lt)
    u = np.interp(yy, m.y, m.u)
    return float(10.0**lt), u, float(np.sqrt(np.mean((u - u_dem) ** 2)) / np.max(np.abs(u_dem)))


def run_chute(block: dict, base: str, slope: float, progress=None):
    """One DEM run and its model: an xarray Dataset (``VARIABLES``; attributes in docs/granular.md)."""
    import xarray as xr

    spec = spec_of(block, base, slope)
    res = chute.run(spec, log=progress)
    prof, ratio, s = res.profiles, res.energy_ratio, res.summary
    y = prof["y"]
    d = 2 * spec.radius
    base_top = s["base_top"]
    window = res.series["t"] > res.series["t"][-1] - spec.average_time
    speed = float(np.mean(np.abs(res.series["u_mean"][window])))
    flowing = bool(speed >= block["stopped_speed_m_s"] and np.isfinite(ratio["t96"]))
    steady = bool(flowing and abs(s["kinetic_drift"]) < block["steady_tolerance"])
    inertial, mu = local_friction(prof, d, spec.density)
    attrs = {
        "base": base, "slope_deg": float(slope), "flowing": int(flowing), "steady": int(steady),
        "kinetic_drift": float(s["kinetic_drift"]), "u_mean_window": speed, "base_top_m": float(base_top),
        "particle_diameter_m": d, "particle_density_kg_m3": spec.density, "restitution": spec.restitution,
        "friction": spec.friction, "rolling_friction": spec.rolling_friction,
        "static_layer_thickness_m": float(s["static_layer_thickness"]),
        "static_bulk_density_kg_m3": float(s["static_bulk_density"]),
        "flowing_particles": int(s["flowing_particles"]), "base_particles": int(s["base_particles"]),
        "time_step_s": float(s["dt"]), "flow_steps": int(s["steps_flow"]),
        "wall_time_s": float(s["wall_time_total"]), "particle_steps_per_cpu_s": float(s["particle_steps_per_cpu_s"]),
        "max_overlap_over_radius": float(s["max_overlap"]),
        "t96": float(ratio["t96"]), "t_ratio_of_sums": float(ratio["ratio_of_sums"]),
        "t96_spin_fluctuation": float(ratio["t96_spin_fluctuation"]),
        "t_quantile": float(block["micropolar"]["t_quantile"]), "samples": int(prof["samples"]),
    }
    nan = np.full(y.size, np.nan)
    model = {"u_model": nan.copy(), "spin_model": nan.copy(), "u_model_low": nan.copy(), "u_model_high": nan.copy(),
             "u_model_fitted_t": nan.copy()}
    if flowing:
        top, mask = _flow_layer(prof, base_top)
        h = top - base_top
        phi = float(np.mean(prof["solid_fraction"][mask]))
        rho = phi * spec.density
        cdf = ratio["cdf_t"]
        qs = np.linspace(0.01, 0.99, 99)
        t_of = lambda q: float(np.interp(q, qs, cdf))  # noqa: E731
        t_use = t_of(block["micropolar"]["t_quantile"])
        u_dem, w_dem = prof["u"][mask], prof["spin_z"][mask]
        yy = y[mask] - base_top
        for name, tq in (("", t_use), ("_low", t_of(0.90)), ("_high", t_of(0.99))):
            m = solve_model(block, base, slope, h, rho, tq)
            model[f"u_model{name}"][mask] = np.interp(yy, m.y, m.u)
            if not name:
                model["spin_model"][mask] = np.interp(yy, m.y, m.omega)
                stiff, iters = m.stiffness, m.iterations
        u_ref = float(np.max(np.abs(u_dem)))
        du = model["u_model"][mask] - u_dem
        w_ref = float(np.max(np.abs(w_dem))) or 1.0
        dw = model["spin_model"][mask] - w_dem
        t_fit, u_fit, rms_fit = fitted_t_model(block, base, slope, h, rho, yy, u_dem)
        model["u_model_fitted_t"][mask] = u_fit
        attrs.update({
            "t_fitted": t_fit, "u_rms_error_rel_fitted_t": rms_fit,
            "flow_depth_m": h, "flow_solid_fraction": phi, "flow_bulk_density_kg_m3": rho,
            "u_surface": float(u_dem[-1]), "u_depth_mean": float(np.average(u_dem, weights=prof["solid_fraction"][mask])),
            "froude": float(laws.froude(slope, h, float(np.average(u_dem, weights=prof["solid_fraction"][mask])))),
            "t_model": t_use, "model_stiffness_kg_m": float(stiff), "model_newton_iterations": int(iters),
            "model_u_surface": float(model["u_model"][mask][-1]),
            "u_rms_error_rel": float(np.sqrt(np.mean(du**2)) / u_ref), "u_max_error_rel": float(np.max(np.abs(du)) / u_ref),
            "spin_rms_error_rel": float(np.sqrt(np.mean(dw**2)) / w_ref),
            "mu_eff_mid": float(np.interp(base_top + 0.5 * h, y, mu)),
        })
    ds = xr.Dataset(coords={"y": array(VARIABLES, "y", y)})
    for name, values in (("solid_fraction", prof["solid_fraction"]), ("u", prof["u"]), ("spin", prof["spin_z"]),
                         ("granular_temperature", prof["temperature"]), ("sigma_xy", prof["sigma_xy"]),
                         ("sigma_yy", prof["sigma_yy"]), ("inertial_number", inertial), ("mu_eff", mu), *model.items()):
        ds[name] = array(VARIABLES, name, np.asarray(values, float))
    q = np.linspace(0.01, 0.99, 99)
    cdf = ratio["cdf_t"] if ratio["cdf_t"].size else np.full(q.size, np.nan)
    ds = ds.assign_coords(probability=array(VARIABLES, "probability", q))
    ds["energy_ratio_quantile"] = array(VARIABLES, "energy_ratio_quantile", np.asarray(cdf, float))
    ds = ds.assign_coords(series_time=array(VARIABLES, "series_time", res.series["t"]))
    ds["kinetic_energy"] = array(VARIABLES, "kinetic_energy", res.series["kinetic"])
    ds["u_mean"] = array(VARIABLES, "u_mean", res.series["u_mean"])
    ds.attrs.update(attrs)
    return ds


def fit_mu_of_i(inertial, mu, i0_fallback: float):
    """(Fit, how): the three-parameter mu(I) fit when the data identify it (mu_s off its bound 0,
    every relative standard error under 0.5), else mu_s and mu_2 at I_0 = i0_fallback."""
    from scipy import optimize

    lo, hi = float(np.min(inertial)), float(np.max(inertial))
    span = f"I in [{lo:.3g}, {hi:.3g}], mu in [{float(np.min(mu)):.3g}, {float(np.max(mu)):.3g}], {inertial.size} points"
    try:
        full = laws.fit_mu_of_i(inertial, mu)
        p, se = full.params, full.stderr
        if p["mu_s"] > 1e-3 and all(se[k] < 0.5 * abs(p[k]) for k in ("mu_s", "mu_2", "I_0")):
            return full, f"three-parameter fit ({span})"
    except InputError:
        pass
    res = optimize.least_squares(lambda q: laws.mu_of_i(inertial, q[0], q[1], i0_fallback) - mu,
                                 [float(np.min(mu)) - 0.05, float(np.max(mu)) + 0.1], bounds=([0, 0], [np.inf, np.inf]),
                                 x_scale="jac", xtol=1e-14, ftol=1e-14, gtol=1e-14)
    out = laws._finish(res, ("mu_s", "mu_2"), inertial.size, fixed={"I_0": float(i0_fallback)})
    return out, (f"the three-parameter fit is not identified by these runs ({span}): mu_s and mu_2 fitted at "
                 f"I_0 = {i0_fallback:g} (granular.fit.i0_fallback, given)")


def fit(datasets: list, block: dict, sources: list[str]) -> dict:
    """The friction-law parameter document from chute datasets (each as ``run_chute`` wrote it)."""
    conf = block["fit"]["confidence"]
    flowing = [ds for ds in datasets if int(ds.attrs["flowing"])]
    if not flowing:
        raise InputError("no run flowed (every slope stopped): nothing to fit; raise the slopes", key="granular.slopes_deg")
    d = float(flowing[0].attrs["particle_diameter_m"])
    ex = block["fit"]["exclude_diameters"] * d
    ii, mm = [], []
    for ds in flowing:
        y = ds["y"].values
        y0, top = ds.attrs["base_top_m"], ds.attrs["base_top_m"] + ds.attrs["flow_depth_m"]
        keep = (y > y0 + ex) & (y < top - ex)
        i, m = ds["inertial_number"].values[keep], ds["mu_eff"].values[keep]
        ok = np.isfinite(i) & np.isfinite(m) & (i > 0)
        ii.append(i[ok])
        mm.append(m[ok])
    ii, mm = np.concatenate(ii), np.concatenate(mm)
    if ii.size < 4:
        raise InputError(f"{ii.size} profile points of the flowing runs lie more than {block['fit']['exclude_diameters']:g} "
                         "diameters from the base top and the flow top: too few for mu(I) (thicker layers, or a "
                         "smaller exclude_diameters)", key="granular.fit.exclude_diameters")
    slopes = sorted({float(ds.attrs["slope_deg"]) for ds in flowing})
    if len(slopes) < 2:
        raise InputError(f"mu(I) needs flowing runs at two slopes at least, got {slopes}", key="granular.slopes_deg")
    mu_i, how = fit_mu_of_i(ii, mm, block["fit"]["i0_fallback"])
    mu1, mu2, i0 = (mu_i.params[k] for k in ("mu_s", "mu_2", "I_0"))
    if not mu2 > mu1:
        raise InputError(f"mu(I) fit gave mu_2 = {mu2:.4g} <= mu_s = {mu1:.4g}", key="granular.slopes_deg")
    # flow rule: Fr = (beta / L) h (tan - mu1) / (d (mu2 - tan)) on the flowing runs
    th = np.array([ds.attrs["slope_deg"] for ds in flowing])
    hh = np.array([ds.attrs["flow_depth_m"] for ds in flowing])
    fr = np.array([ds.attrs["froude"] for ds in flowing])
    tan = np.tan(np.radians(th))
    x = hh * (tan - mu1) / (d * (mu2 - tan))
    inside = (tan > mu1) & (tan < mu2)
    if not inside.any():
        raise InputError(f"no flowing slope lies between the fitted theta_1 = {math.degrees(math.atan(mu1)):.2f} and "
                         f"theta_2 = {math.degrees(math.atan(mu2)):.2f} deg", key="granular.slopes_deg")
    ratio = float(np.sum(x[inside] * fr[inside]) / np.sum(x[inside] ** 2))  # beta / L, least squares
    # stopping bracket at the layer thickness: highest stopped slope below the lowest flowing one
    stopped = sorted(float(ds.attrs["slope_deg"]) for ds in datasets if not int(ds.attrs["flowing"]))
    below = [s for s in stopped if s < min(slopes)]
    method = "beta given (granular.fit.beta), L = beta / (beta / L)"
    beta, length = block["fit"]["beta"], None
    if below:
        th_b = 0.5 * (max(below) + min(slopes))
        tb = math.tan(math.radians(th_b))
        if mu1 < tb < mu2:
            h_static = float(np.mean([ds.attrs["static_layer_thickness_m"] for ds in datasets]))
            length = h_static * (tb - mu1) / (mu2 - tb) / d  # h_stop(theta_b) = h: L in diameters
            beta = ratio * length
            method = (f"h_stop({th_b:g} deg) = {h_static:.4g} m (stopped at {max(below):g}, flowing at {min(slopes):g} deg)"
                      ", beta = L (beta / L)")
    if length is None:
        length = beta / ratio
    pred = ratio * x
    note = (f"mu(I): {how}; mu1 = mu_s and mu2 = mu_2 of the mu(I) fit; beta / L = {ratio:.6g} from the Froude numbers of "
            f"{int(inside.sum())} flowing runs (rms {float(np.sqrt(np.mean((fr[inside] - pred[inside]) ** 2))):.4g}); "
            + method)
    doc = laws.parameter_document({"mu1": mu1, "mu2": mu2, "L": length, "beta": beta}, d, mu_i=mu_i,
                                  confidence=conf, data=list(sources), note=note)
    doc["provenance"]["method"] = "mu(I) least squares on the DEM profiles; flow rule from it (see note)"
    doc["provenance"]["n_points"] = int(ii.size)
    doc["provenance"]["rms_residual"] = mu_i.rms
    doc["runs"] = [{
        "source": src, "base": ds.attrs["base"], "slope_deg": float(ds.attrs["slope_deg"]),
        "flowing": bool(int(ds.attrs["flowing"])), "steady": bool(int(ds.attrs["steady"])),
        **({k: float(ds.attrs[k]) for k in ("flow_depth_m", "u_surface", "u_depth_mean", "froude", "t96", "t_model",
                                             "model_u_surface", "u_rms_error_rel", "u_max_error_rel",
                                             "spin_rms_error_rel")} if int(ds.attrs["flowing"]) else {}),
        **({k: float(ds.attrs[k]) for k in ("t_fitted", "u_rms_error_rel_fitted_t") if k in ds.attrs}
           if int(ds.attrs["flowing"]) else {}),
    } for ds, src in zip(datasets, sources)]
    laws.validate_document(doc, "<document>")
    return doc
