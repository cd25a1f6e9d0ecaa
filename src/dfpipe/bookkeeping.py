"""What each stage reads of a scene, and the record a terrain.nc keeps of the scene it was built for.

The workflow (workflow/rules/common.smk) and the CLI share these definitions:

- :data:`STAGE_BLOCKS` names the scene blocks each stage reads. A rule declares its scene
  file ``ancient()`` (declared, but its time stamp does not trigger a rerun) and passes
  :func:`block_digest` of its blocks as a ``params:`` entry, so Snakemake reruns a job when
  one of *its* blocks changes and not when an unrelated block does (docs/interfaces.md,
  "What triggers a rerun").
- :func:`scene_input_files` lists every file the terrain stage reads for a scene (terrain
  raster and its ``.prj``, GeoJSON polygons, area rasters): the terrain rule declares them.
- ``dfpipe terrain`` writes ``scene`` and ``terrain_digest`` global attributes
  (:func:`terrain_record`); ``dfpipe runout``, ``erosion`` and ``reservoir`` refuse a file
  built for another scene or other terrain blocks (:func:`check_built_for`, exit 2).
- :func:`study_slug` is the folder of a study's own outputs, ``results/<study>/``.
"""

from __future__ import annotations

import hashlib
import json
import logging
import re
from pathlib import Path

from dfpipe.errors import InputError

log = logging.getLogger("dfpipe")

# The blocks (top-level keys, or "block.key" for one key of a block) each stage reads.
# "-reservoir.footprint" removes that key from the reservoir block: the footprint is the terrain's.
STAGE_BLOCKS: dict[str, tuple[str, ...]] = {
    "terrain": ("name", "crs", "terrain", "release", "erodible_bed", "gauges", "reservoir.footprint"),
    "runout": ("name", "runout", "release", "inflow", "erodible_bed", "gauges"),
    "erosion": ("name", "erodible_bed"),
    "reservoir": ("name", "reservoir", "-reservoir.footprint"),
    "ensemble": ("name", "ensemble"),
    "resolution": ("name", "crs", "terrain", "release", "erodible_bed", "gauges", "runout", "resolution_check"),
}

SCENE_ATTR = "scene"
DIGEST_ATTR = "terrain_digest"


def stage_blocks(scene: dict, stage: str) -> dict:
    """The part of a (validated) scene that ``stage`` reads."""
    out: dict = {}
    for key in STAGE_BLOCKS[stage]:
        drop = key.startswith("-")
        block, _, sub = key.lstrip("-").partition(".")
        if drop:
            if isinstance(out.get(block), dict):
                out[block] = {k: v for k, v in out[block].items() if k != sub}
            continue
        value = scene.get(block)
        if sub:
            value = value.get(sub) if isinstance(value, dict) else None
            if value is not None:
                out.setdefault(block, {})[sub] = value
        elif value is not None:
            out[block] = value
    return out


def block_digest(scene: dict, stage: str) -> str:
    """A short SHA-256 of the blocks ``stage`` reads (defaults filled, keys sorted)."""
    text = json.dumps(stage_blocks(scene, stage), sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _area_files(items) -> list[str]:
    return [item[k] for item in items or [] for k in ("polygon", "raster") if isinstance(item, dict) and item.get(k)]


def scene_input_files(scene: dict) -> list[str]:
    """Every file the terrain stage reads for ``scene``, resolved as ``dfpipe.scene.resolve_path`` does."""
    from dfpipe.scene import resolve_path

    t = scene.get("terrain") or {}
    names = []
    if t.get("source") == "file" and t.get("path"):
        names.append(t["path"])
    names += _area_files(scene.get("release"))
    names += _area_files(t.get("structures"))
    names += _area_files((scene.get("erodible_bed") or {}).get("areas"))
    footprint = (scene.get("reservoir") or {}).get("footprint")
    names += _area_files([footprint] if footprint else [])
    files = []
    for name in names:
        p = resolve_path(scene, name)
        files.append(str(p))
        prj = p.with_suffix(".prj")
        if p.suffix.lower() == ".asc" and prj.exists():  # ESRI ASCII grid: its CRS is in the sidecar
            files.append(str(prj))
    return list(dict.fromkeys(files))


def runout_input_files(scene: dict) -> list[str]:
    """The files the runout stage reads besides terrain.nc: the hydrograph CSVs of the ``inflow``
    items and the GeoJSON files of inflow areas (resolved as ``dfpipe.scene.resolve_path`` does); the
    runout rule declares them."""
    from dfpipe.scene import resolve_path

    names = [name for it in scene.get("inflow") or [] for name in (it.get("hydrograph"), it.get("polygon")) if name]
    return list(dict.fromkeys(str(resolve_path(scene, name)) for name in names))


def terrain_record(scene: dict) -> dict:
    """Global attributes of a terrain.nc: the scene name and the digest of its terrain blocks."""
    return {SCENE_ATTR: str(scene.get("name", "")), DIGEST_ATTR: block_digest(scene, "terrain")}


def check_built_for(ds, scene: dict, path: str | Path, what: str = "terrain.nc") -> None:
    """Refuse (InputError, exit 2) a terrain.nc (or runout.nc) that records another scene or other terrain blocks.

    A file without the record (not written by ``dfpipe terrain``: a hand-made terrain of a test or
    benchmark) is accepted unchecked, said at INFO level so that an error stays the only line a
    quiet run prints.
    """
    attrs = getattr(ds, "attrs", {}) or {}
    want = terrain_record(scene)
    if SCENE_ATTR not in attrs and DIGEST_ATTR not in attrs:
        log.info("%s records no scene (attributes '%s', '%s'); not checked against %s", path, SCENE_ATTR,
                    DIGEST_ATTR, scene.get("_file", "the scene"))
        return
    if str(attrs.get(SCENE_ATTR, "")) != want[SCENE_ATTR]:
        raise InputError(f"this {what} was built for scene '{attrs.get(SCENE_ATTR, '')}', not "
                         f"'{want[SCENE_ATTR]}' ({scene.get('_file', 'scene')}); rebuild it with dfpipe terrain",
                         file=str(path), key=f"attribute {SCENE_ATTR}")
    if DIGEST_ATTR in attrs and str(attrs[DIGEST_ATTR]) != want[DIGEST_ATTR]:
        raise InputError(f"this {what} was built from other terrain blocks ({', '.join(STAGE_BLOCKS['terrain'])}) "
                         f"than {scene.get('_file', 'the scene')} now has ({attrs[DIGEST_ATTR]} != "
                         f"{want[DIGEST_ATTR]}); rebuild it with dfpipe terrain",
                         file=str(path), key=f"attribute {DIGEST_ATTR}")


def study_slug(config: dict) -> str:
    """The study's folder name under results/: its ``study`` name, lower case, runs of other characters as '_'."""
    name = str(config.get("study") or "study")
    slug = re.sub(r"[^a-z0-9.-]+", "_", name.lower()).strip("_.")
    return slug or "study"


# Which workflow rule (and dfpipe subcommand) writes each kind of file: a corrupt input is named with
# the rule that made it and the --forcerun that rebuilds it. Matched on the path's last parts.
PRODUCERS: tuple[tuple[str, str, str], ...] = (
    (r"(^|/)terrain\.nc$", "terrain", "dfpipe terrain"),
    (r"(^|/)runout\.nc$", "runout", "dfpipe runout"),
    (r"(^|/)bed_budget\.csv$", "erosion_budget", "dfpipe erosion"),
    (r"(^|/)reservoir/[^/]+\.nc$", "reservoir_case", "dfpipe reservoir"),
    (r"(^|/)ensemble/members/[^/]+\.nc$", "ensemble_member", "dfpipe ensemble member"),
    (r"(^|/)ensemble/members\.csv$", "ensemble_table", "dfpipe ensemble sample"),
    (r"(^|/)ensemble/ensemble\.nc$", "ensemble_aggregate", "dfpipe ensemble aggregate"),
    (r"(^|/)rheology/[^/]+$", "rheology", "dfpipe rheology"),
    (r"(^|/)surfaces\.json$", "surrogate_fit", "dfpipe surrogate fit"),
    (r"(^|/)capture\.(nc|yaml)$", "capture", "dfpipe surrogate capture"),
)


def rebuild_hint(path: str | Path) -> str:
    """'made by <command> (workflow rule <rule>; rebuild: snakemake --forcerun <rule> -- <path>)', or ''."""
    p = Path(path).as_posix()
    for pattern, rule, command in PRODUCERS:
        if re.search(pattern, p):
            return (f"it is made by `{command}` (workflow rule {rule}); rebuild it with "
                    f"`snakemake --cores 2 --forcerun {rule} -- {p}`")
    return ""
