"""The rheology stage: viscometer CSV -> fits, concentration laws, parameter samples.

``compute`` does all the work and writes nothing, so bad input or a failed fit
leaves no partial output; ``dfpipe.rheology.outputs.write_outputs`` then writes.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from dfpipe.errors import InputError
from dfpipe.rheology.couette import Geometry
from dfpipe.rheology.flowcurve import SampleAnalysis, analyse_sample
from dfpipe.rheology.io import Readings, read_viscometer_csv
from dfpipe.rheology.laws import Law, fit_law, residual_correlation
from dfpipe.rheology.sampling import CvDistribution, check_finite, cv_distribution, joint_samples, sample_cv

log = logging.getLogger("dfpipe.rheology")


@dataclass
class StageResult:
    readings: Readings
    analyses: list[SampleAnalysis]
    laws: dict  # "tau_y", "eta_B" -> Law; "groups" -> {fines: {...}}
    rho: float
    cv_dist: CvDistribution
    c_v: np.ndarray
    tau_y: np.ndarray
    eta_b: np.ndarray
    alpha: float  # cup / bob radius ratio


def geometry_of(block: dict, file: str) -> Geometry:
    g = block["geometry"]
    if not g["cup_radius_mm"] > g["bob_radius_mm"]:
        raise InputError("cup radius must exceed the bob radius", file=file, key="rheology.geometry.cup_radius_mm")
    return Geometry(g["bob_radius_mm"] * 1e-3, g["cup_radius_mm"] * 1e-3, g["immersed_length_mm"] * 1e-3)


def compute(block: dict, data_path: str | Path, config_file: str) -> StageResult:
    geometry = geometry_of(block, config_file)
    readings = read_viscometer_csv(data_path, geometry)
    analyses = []
    for i, (sample, g) in enumerate(readings.steps.groupby("sample", sort=False)):
        analyses.append(analyse_sample(str(sample), g["omega"].to_numpy(), g["tau_b"].to_numpy(), geometry.alpha,
                                       models=block["models"], n_random=block["multistart"], seed=block["seed"] + i))
        log.info("sample %s: %d steps fitted", sample, len(g))
    tau_law, eta_law, groups = _laws(readings, analyses, block)
    rho = residual_correlation(tau_law, eta_law)
    dist = cv_distribution(block["c_v"], tau_law, config_file)
    if dist.lower < tau_law.cv_min - 1e-9 or dist.upper > tau_law.cv_max + 1e-9:
        log.warning("C_v range [%g, %g] extrapolates the laws fitted on [%g, %g]", dist.lower, dist.upper,
                    tau_law.cv_min, tau_law.cv_max)
    rng = np.random.default_rng(block["seed"])
    c_v = sample_cv(dist, block["samples"], rng)
    tau_y, eta_b = joint_samples(tau_law, eta_law, rho, c_v, rng, block["parameter_uncertainty"])
    check_finite(c_v, tau_y, eta_b)
    return StageResult(readings, analyses, {"tau_y": tau_law, "eta_B": eta_law, "groups": groups}, rho, dist,
                       c_v, tau_y, eta_b, geometry.alpha)


def _law_inputs(readings: Readings, analyses: list[SampleAnalysis], conversion: str) -> pd.DataFrame:
    rows = []
    for a in analyses:
        b = a.get("bingham", conversion)
        s = readings.samples.loc[a.sample]
        rows.append({"sample": a.sample, "c_v": s["c_v"], "fines": s["fines"], "tau_y": b.value("tau_y"),
                     "mu_B": b.value("mu_B"), "ill_conditioned": b.ill_conditioned})
    return pd.DataFrame(rows)


def _laws(readings, analyses, block) -> tuple[Law, Law, dict]:
    df = _law_inputs(readings, analyses, block["fit_on"])
    if df["ill_conditioned"].any():
        log.warning("ill-conditioned Bingham fits in the laws: %s", ", ".join(df.loc[df["ill_conditioned"], "sample"]))
    tau = fit_law(df["c_v"], df["tau_y"], "tau_y", "Pa", readings.file)
    eta = fit_law(df["c_v"], df["mu_B"], "eta_B", "Pa s", readings.file)
    groups = {}
    if block["group_by_fines"] and df["fines"].notna().all():
        for fines, g in df.groupby(df["fines"].round(4)):
            if len(g) >= 3 and g["c_v"].round(6).nunique() >= 2:
                groups[float(fines)] = {"tau_y": fit_law(g["c_v"], g["tau_y"], "tau_y", "Pa"),
                                        "eta_B": fit_law(g["c_v"], g["mu_B"], "eta_B", "Pa s")}
    return tau, eta, groups
