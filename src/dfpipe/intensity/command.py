"""``dfpipe intensity SCENE --runout runout.nc --scheme NAME -o map.tif``: a class map of one runout."""

from __future__ import annotations

import logging


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "intensity",
        help="intensity or hazard-zone class map of one runout (the ensemble's class tables)",
        description="Classify the peak maps of one runout (peak flow thickness, speed, pressure) with one class "
        "table of the scene (ensemble.intensity, else the defaults: Swiss debris-flow intensity, Austrian hazard "
        "zones; docs/ensemble.md) and write a GeoTIFF: 1 = the table's first (most severe) class, 0 = none; the "
        "log gives each class's area.",
    )
    p.add_argument("scene", help="scene YAML file")
    p.add_argument("--runout", required=True, help="runout.nc")
    p.add_argument("--scheme", required=True, help="class table name (e.g. swiss_debris_flow)")
    p.add_argument("-o", "--output", required=True, help="GeoTIFF to write")
    add_common(p)
    p.set_defaults(func=run, output_files=("output",))
    from dfpipe.intensity import hazard_command  # the hazard matrix over scenarios: `dfpipe hazard`

    hazard_command.add_parser(subparsers)


def run(args) -> int:
    import numpy as np

    from dfpipe.bookkeeping import check_built_for
    from dfpipe.errors import InputError
    from dfpipe.intensity.classes import QUANTITIES, class_areas, class_map, describe, schemes_of
    from dfpipe.io.grid import crs_wkt_of, read_netcdf, write_geotiff
    from dfpipe.scene import load_scene

    scene = load_scene(args.scene)
    schemes = schemes_of(scene)
    if args.scheme not in schemes:
        raise InputError(f"no class table {args.scheme!r} (the scene has {', '.join(schemes)})", file=args.scene,
                         key="ensemble.intensity")
    ds = read_netcdf(args.runout)
    check_built_for(ds, scene, args.runout, "runout.nc")
    table = schemes[args.scheme]
    classes = class_map(table, {q: ds[q].values for q in QUANTITIES})
    rules = describe(table)
    write_geotiff(args.output, classes.astype(np.float32), ds["x"].values, ds["y"].values, crs_wkt_of(ds), "1",
                  f"{args.scheme} class (1 = first): " + "; ".join(rules))
    cell = abs(float(ds["x"].values[1] - ds["x"].values[0])) * abs(float(ds["y"].values[1] - ds["y"].values[0]))
    areas = class_areas(table, classes, cell)
    logging.getLogger("dfpipe.intensity").info("%s of %s: %s", args.scheme, scene["name"],
                                               ", ".join(f"{k} {v:.6g} m2" for k, v in areas.items()))
    return 0
