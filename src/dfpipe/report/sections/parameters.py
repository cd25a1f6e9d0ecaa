"""Scene and parameters: what produced a scene's maps.

The scene file is read and validated as the stages read it (``dfpipe.scene.load_scene``);
the runout and reservoir blocks are compared with their schema defaults (the
schema's own ``default`` values, filled by ``dfpipe.scene``'s validator into an
empty block), and every option that differs is listed with its default and the
schema's description. The friction model and its parameters are always listed.
The release is given as the scene states it and as the terrain stage made it
(terrain.nc ``release_thickness``); the run itself (spacing, particles, steps,
stop reason, wall time) comes from runout.nc's attributes and ``particles`` series.
"""

from __future__ import annotations

import functools
import re

import numpy as np

from dfpipe.report.html import Section, Table, slug
from dfpipe.report.sections.tables import flatten
from dfpipe.report.study import Study

BLOCKS = (("runout", "runout.schema.yaml"), ("reservoir", "reservoir.schema.yaml"))
FRICTION_KEYS = {  # the parameters each friction model uses: always shown
    "manning_coulomb": ("friction_angle_deg", "manning_n"),
    "voellmy": ("voellmy_mu", "voellmy_xi"),
    "bingham": ("tau_y_pa", "eta_b_pa_s", "bingham_law", "bingham_from", "bingham_statistic"),
    "pouliquen_forterre": ("pf_mu1", "pf_mu2", "pf_mu3", "pf_beta", "pf_length_m", "pf_froude_offset", "pf_exponent",
                           "granular_from"),
}
RUN_ATTRS = (  # runout.nc attribute, label, unit
    ("particle_spacing", "initial particle spacing", "m"),
    ("particles_initial", "particles at the start", ""),
    ("steps", "time steps", ""),
    ("stop_reason", "stop reason", ""),
    ("solver_wall_time_s", "solver wall time", "s"),
    ("initial_volume", "initial (released) volume", "m³"),
)


@functools.lru_cache(maxsize=None)
def schema_defaults(schema_name: str) -> dict:
    """The defaults of a block's schema: an empty block filled by the scene validator."""
    from dfpipe.scene import _defaulting_validator, _registry_and_schemas

    registry, schemas = _registry_and_schemas()
    data: dict = {}
    for _ in _defaulting_validator()(schemas[schema_name], registry=registry).iter_errors(data):
        pass  # required keys without defaults (e.g. a reservoir footprint) are not defaults
    return data


def description(schema_name: str, dotted: str) -> str:
    """First sentence of the schema description of ``dotted`` (e.g. 'friction.manning_n')."""
    from dfpipe.scene import _registry_and_schemas

    node = _registry_and_schemas()[1].get(schema_name, {})
    for part in dotted.split("."):
        node = (node.get("properties") or {}).get(part.split("[")[0], {}) if isinstance(node, dict) else {}
    text = " ".join(str(node.get("description", "")).split())
    first = re.split(r"(?<=[a-z0-9)\]])\.\s+(?=[A-Z])", text)[0].rstrip(".")  # not at "eqs. 5-7"
    return first if len(first) <= 140 else first[:137] + "…"


def differing(block: dict, schema_name: str) -> list[tuple[str, object, object]]:
    """(dotted key, value, default or None) of every leaf of ``block`` that differs from the schema default."""
    defaults = dict(flatten(schema_defaults(schema_name)))
    out = []
    for key, value in flatten(block):
        if key.startswith("_"):
            continue
        if key not in defaults:
            out.append((key, value, None))
        elif not _same(value, defaults[key]):
            out.append((key, value, defaults[key]))
    return out


def _same(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return float(a) == float(b)
    return a == b


def build(study: Study, scene: str) -> Section:
    from dfpipe.errors import InputError
    from dfpipe.scene import load_scene

    key, title = f"{slug(scene)}-parameters", "Scene and parameters"
    path = study.scene_file(scene)
    section = Section(key=key, title=title)
    if not path.is_file():
        section.absent = f"scene file {study.relative(path)} not found"
        return section
    try:
        spec = load_scene(study.use(path))
    except InputError as exc:  # the stages would have stopped on it too
        section.notes.append(f"The scene file does not validate: {exc}")
        return section
    section.notes.append(f"From {study.relative(path)}" + (f": {spec['description']}." if spec.get("description")
                                                             else "."))
    from dfpipe.scene import read_yaml

    raw = read_yaml(path)  # the release as written (the validated copy has defaults filled in)
    section.tables.append(release_table(study, scene, dict(spec, release=raw.get("release", spec.get("release", [])))))
    for block, schema in BLOCKS:
        if block in spec:
            section.tables.append(options_table(block, schema, spec[block]))
    section.tables.append(run_table(study, scene))
    return section


def options_table(block: str, schema: str, values: dict) -> Table:
    rows = []
    shown = set()
    if block == "runout":
        friction = values.get("friction", {})
        model = friction.get("model", "manning_coulomb")
        defaults = dict(flatten(schema_defaults(schema)))
        for k in ("model",) + FRICTION_KEYS.get(model, ()):
            dotted = f"friction.{k}"
            if k in friction:
                default = defaults.get(dotted)
                rows.append([dotted, friction[k], "(no default)" if default is None else default,
                             "same as default" if _same(friction[k], default) else "set", description(schema, dotted)])
                shown.add(dotted)
    for dotted, value, default in differing(values, schema):
        if dotted in shown or (dotted.startswith("friction.") and dotted.split(".")[1] not in
                               ("model",) + FRICTION_KEYS.get(values.get("friction", {}).get("model"), ())):
            continue  # parameters of another friction model than the one used
        rows.append([dotted, value, "(no default)" if default is None else default, "set",
                     description(schema, dotted)])
    caption = (f"{block} options: the friction model and every option that differs from its schema default "
               f"(docs/scenes.md); all others are at their defaults" if block == "runout" else
               f"{block} options that differ from their schema defaults (docs/scenes.md)")
    return Table(caption, ["option", "value", "schema default", "", "meaning"], rows)


def release_table(study: Study, scene: str, spec: dict) -> Table:
    """Each release area as the scene gives it, and the thickness and volume the terrain stage made of it."""
    rows = []
    grid = None
    tpath = study.terrain(scene)
    if tpath.is_file():
        ds = study.dataset(tpath)
        if "release_thickness" in ds.variables and "x" in ds.coords and "y" in ds.coords:
            h = np.nan_to_num(np.asarray(ds["release_thickness"].values, float))
            x, y = ds["x"].values.astype(float), ds["y"].values.astype(float)
            dx = abs(float(x[1] - x[0])) if len(x) > 1 else float(ds.attrs.get("cell_size", 1.0))
            dy = abs(float(y[0] - y[1])) if len(y) > 1 else dx
            cos = (np.cos(np.radians(np.nan_to_num(ds["slope"].values))) if "slope" in ds.variables
                   else np.ones_like(h))
            grid = (x, y, h, dx * dy, cos)
    for i, rel in enumerate(spec.get("release", [])):
        name = rel.get("name", f"release {i + 1}")
        given = ", ".join(f"{k} = {_short(v)}" for k, v in rel.items() if k != "name")
        made = ""
        if grid is not None and "box" in rel:
            x, y, h, area, cos = grid
            x0, y0, x1, y1 = rel["box"]
            inside = ((x[None, :] >= min(x0, x1)) & (x[None, :] <= max(x0, x1))
                      & (y[:, None] >= min(y0, y1)) & (y[:, None] <= max(y0, y1)) & (h > 0))
            if inside.any():
                vol = float((h[inside] / cos[inside]).sum() * area)
                made = (f"{int(inside.sum())} cells, thickness {h[inside].mean():.3g} m (normal to the bed, "
                        f"max {h[inside].max():.3g} m), volume {vol:.4g} m³")
        rows.append([name, given, made or "see the terrain summary"])
    if grid is not None:
        x, y, h, area, cos = grid
        wet = h > 0
        if wet.any():
            rows.append(["all releases (terrain.nc)", "",
                         f"{int(wet.sum())} cells, {wet.sum() * area:.4g} m² plan area, mean thickness "
                         f"{h[wet].mean():.3g} m, volume Σ h·A/cos θ = "
                         f"{float((h[wet] / cos[wet]).sum() * area):.4g} m³"])
    return Table("Release: as the scene gives it, and as the terrain stage made it", ["release", "scene file",
                                                                                       "terrain.nc"], rows)


def _short(v) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_short(e) for e in v) + "]"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def run_table(study: Study, scene: str) -> Table:
    """The runout run: spacing, particles at start and end, steps, stop reason, wall time (runout.nc)."""
    path = study.runout(scene)
    caption = "Runout run (runout.nc attributes and particles series)"
    if not path.is_file():
        return Table(caption, ["quantity", "value", "unit"], [["runout.nc", "not part of this study", ""]])
    ds = study.dataset(path)
    rows = []
    for attr, label, unit in RUN_ATTRS:
        rows.append([label, ds.attrs.get(attr, "not recorded"), unit if attr in ds.attrs else ""])
        if attr == "particles_initial" and "particles" in ds.variables and ds["particles"].size:
            p = np.asarray(ds["particles"].values)
            rows.append(["particles at the end", int(p[-1]), ""])
            rows.append(["most particles at an output time", int(p.max()), ""])
    if "time" in ds.coords and ds["time"].size:
        from dfpipe.report.sections.common import seconds

        rows.append(["last output time", float(seconds(ds["time"].values)[-1]), "s"])
    job = study.scene_dir(scene) / "benchmarks" / "runout.tsv"
    if job.is_file():
        from dfpipe.report.provenance import benchmark_rows

        for name, wall, *_ in benchmark_rows(study.results):
            if name == f"{scene} : runout":
                rows.append(["runout job wall time (Snakemake benchmark)", wall, "s"])
    return Table(caption, ["quantity", "value", "unit"], rows)
