"""``dfpipe hazard --config STUDY.yaml --results results -o hazard_level.tif``: the hazard matrix of a study."""

from __future__ import annotations

import logging


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "hazard",
        help="hazard levels from the study's scenarios with return periods (hazard_matrix block)",
        description="Combine the intensity maps of the study's scenarios (results/<scene>/intensity/<scheme>.tif, "
        "from `dfpipe intensity`) with their return periods through the hazard matrix (default: the Swiss "
        "hazard-level diagram) into one GeoTIFF of levels 0 none .. 4 red, the highest over the scenarios, and a "
        "YAML summary (areas per level, the matrix used).",
    )
    p.add_argument("--config", nargs="+", required=True, help="study config file(s), later wins")
    p.add_argument("--results", default="results", help="the results folder")
    p.add_argument("-o", "--output", required=True, help="hazard-level GeoTIFF to write")
    p.add_argument("--summary", default=None, help="YAML summary (default: beside the map)")
    add_common(p)
    p.set_defaults(func=run, output_files=("output", "summary"))


def run(args) -> int:
    from pathlib import Path

    import numpy as np
    import rasterio
    import yaml

    from dfpipe.errors import InputError
    from dfpipe.intensity.hazard import LEVELS, PROBABILITY, SWISS_MATRIX, hazard_map
    from dfpipe.io.atomic import write_text_atomic
    from dfpipe.io.grid import write_geotiff
    from dfpipe.scene import load_study

    study, source = load_study(args.config, "hazard_matrix")
    block = study["hazard_matrix"]
    matrix = block.get("matrix") or SWISS_MATRIX
    scenarios, ref = [], None
    for sc in block["scenarios"]:
        if sc["scene"] not in study["scenes"]:
            raise InputError(f"scene {sc['scene']!r} is not one of the study's scenes", file=source,
                             key="hazard_matrix.scenarios[].scene")
        path = Path(args.results) / sc["scene"] / "intensity" / f"{block['scheme']}.tif"
        if not path.is_file():
            raise InputError(f"intensity map not found (made by `dfpipe intensity`, rule intensity_map): {path}",
                             file=source, key="hazard_matrix.scheme")
        with rasterio.open(path) as src:
            classes = src.read(1)
            rules = src.descriptions[0] or ""
            if ref is None:
                ref = (src.transform, src.crs, src.width, src.height)
        names = [r.split(":")[0].strip() for r in rules.split(": ", 1)[-1].split(";")] if rules else []
        scenarios.append((classes, names, float(sc["return_period_years"])))
    levels = hazard_map(scenarios, matrix)
    transform, crs, width, height = ref
    x = transform.c + (np.arange(width) + 0.5) * transform.a
    y = transform.f + (np.arange(height) + 0.5) * transform.e
    write_geotiff(args.output, levels.astype(np.float32), x, y, crs.to_wkt() if crs else None, "1",
                  "hazard level: " + ", ".join(f"{k} {name}" for k, name in enumerate(LEVELS)))
    cell = abs(transform.a * transform.e)
    summary = {"scheme": block["scheme"], "levels": list(LEVELS),
               "area_m2": {name: float((levels == k).sum()) * cell for k, name in enumerate(LEVELS) if k},
               "scenarios": [{"scene": s["scene"], "return_period_years": float(s["return_period_years"])}
                             for s in block["scenarios"]],
               "probability_classes_years": {name: upper for name, upper in PROBABILITY[:-1]},
               "matrix": matrix, "matrix_source": "Swiss hazard-level diagram (BWW/BRP/BUWAL 1997), as commonly "
               "reproduced; unverified against the 1997 text" if not block.get("matrix") else "the study config"}
    out = Path(args.summary) if args.summary else Path(args.output).with_suffix(".yaml")
    write_text_atomic(out, yaml.safe_dump(summary, sort_keys=False))
    logging.getLogger("dfpipe.hazard").info("hazard levels: %s", ", ".join(f"{k} {v:.6g} m2"
                                                                          for k, v in summary["area_m2"].items()))
    return 0
