"""Residuals of a scene's runout with changed parameters against the observations."""

from __future__ import annotations

import copy
import math

import numpy as np

from dfpipe.calibrate.objective import area_residuals, area_scores, crossing_time, gauge_residuals
from dfpipe.errors import InputError

PREFIXES = ("runout.", "erodible_bed.")


def set_key(scene: dict, dotted: str, value: float) -> None:
    node = scene
    parts = dotted.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise KeyError(dotted)
    node[parts[-1]] = float(value)


def check_keys(scene: dict, parameters: dict, cfg_file: str) -> None:
    """Every key is calibratable and valid at both bounds; bounds ordered."""
    from dfpipe.scene import validate

    for key, (lo, hi) in parameters.items():
        where = f"parameters.{key}"
        if not key.startswith(PREFIXES) or key.startswith("erodible_bed.areas"):
            raise InputError("only runout.* and erodible_bed.* keys (not areas) can be calibrated (the "
                             "others would need a new terrain)", file=cfg_file, key=where)
        if key.startswith("erodible_bed.") and not scene.get("erodible_bed"):
            raise InputError("the scene has no erodible_bed block", file=cfg_file, key=where)
        if not lo < hi:
            raise InputError(f"bounds must be [lower, upper] with lower < upper, got [{lo}, {hi}]",
                             file=cfg_file, key=where)
        for v in (lo, hi):
            trial = {k: copy.deepcopy(val) for k, val in scene.items() if not k.startswith("_")}
            try:
                set_key(trial, key, v)
            except KeyError:
                raise InputError("not a key of the scene", file=cfg_file, key=where) from None
            try:
                validate(trial, "scene.schema.yaml", cfg_file)
            except InputError as exc:
                raise InputError(f"{v} is not allowed for {key}: {exc.message}", file=cfg_file, key=where) from None


class RunoutObjective:
    """Callable x -> residuals; keeps one record (arrivals, peaks, area scores) per run."""

    def __init__(self, terrain, scene: dict, names: list[str], cfg: dict, gauges=None, mask=None):
        self.terrain, self.scene, self.names, self.cfg = terrain, scene, names, cfg
        self.gauges, self.mask = gauges, mask
        self.records: list[dict] = []

    def scene_at(self, x) -> dict:
        s = copy.deepcopy(self.scene)
        for n, v in zip(self.names, x):
            set_key(s, n, v)
        return s

    def __call__(self, x) -> np.ndarray:
        from dfpipe.errors import SolverError
        from dfpipe.runout.simulate import simulate

        rec = {n: float(v) for n, v in zip(self.names, x)}
        try:
            ds = simulate(self.terrain, self.scene_at(x)).dataset
        except SolverError as exc:  # a blow-up at extreme parameters: the worst objective, not the end
            import logging

            logging.getLogger("dfpipe.calibrate").warning("runout stopped at %s: %s", rec, exc)
            rec["objective"] = math.inf
            self.records.append(rec)
            return np.array([math.inf])
        w, thr = self.cfg["weights"], self.cfg["threshold_m"]
        parts = []
        if self.gauges:
            t = ds["time"].values
            names = [str(g) for g in ds["gauge"].values]
            h = {g: ds["gauge_thickness"].values[names.index(g)] for g in self.gauges}
            pb = {g: ds["gauge_pore_pressure"].values[names.index(g)] for g in self.gauges}
            parts.append(gauge_residuals(t, h, self.gauges, w["thickness"], w["arrival"], thr, pb,
                                         w["pore_pressure"]))
            for g in self.gauges:
                rec[f"{g}_arrival_s"] = crossing_time(t, h[g], thr)
                rec[f"{g}_peak_m"] = float(np.max(h[g]))
                if self.gauges[g].pore_pressure is not None:
                    rec[f"{g}_peak_pore_pressure_kpa"] = float(np.max(pb[g]))
        if self.mask is not None:
            cell = abs(float(ds.x[1] - ds.x[0]) * float(ds.y[0] - ds.y[1]))
            sc = area_scores(ds["peak_flow_thickness"].values, self.mask, cell, thr)
            rec.update(sc)
            parts.append(area_residuals(sc, w["area"]))
        r = np.concatenate(parts)
        rec["objective"] = float(np.sum(r * r)) if np.all(np.isfinite(r)) else math.inf
        self.records.append(rec)
        return r
