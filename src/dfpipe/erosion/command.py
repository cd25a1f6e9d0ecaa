"""`dfpipe erosion SCENE.yaml --terrain terrain.nc --runout runout.nc -o bed_budget.csv`"""

from __future__ import annotations

import logging


def add_parser(sub) -> None:
    from dfpipe.cli import add_common

    p = sub.add_parser(
        "erosion",
        help="budget of the erodible bed per area after a runout (CSV) and the final bed elevation map",
        description="For each area of the scene's erodible_bed block: cells, available volume (m3), eroded "
        "volume (m3), eroded fraction, maximum erosion depth (m, vertical) and exhausted cells; a row 'all' "
        "sums the bed. Optionally writes the final bed elevation (terrain minus erosion) as GeoTIFF.",
    )
    p.add_argument("scene", help="scene YAML file with an erodible_bed block")
    p.add_argument("--terrain", required=True, help="terrain.nc of the scene")
    p.add_argument("--runout", required=True, help="runout.nc of the scene")
    p.add_argument("-o", "--output", required=True, help="CSV budget (written atomically)")
    p.add_argument("--bed-map", default=None, help="GeoTIFF of the final bed elevation (m)")
    add_common(p)
    p.set_defaults(func=run, output_files=("output", "bed_map"))


def run(args) -> int:
    from dfpipe.bookkeeping import check_built_for
    from dfpipe.erosion.budget import bed_budget
    from dfpipe.errors import InputError
    from dfpipe.io.csv_output import write_table_csv
    from dfpipe.io.grid import crs_wkt_of, read_netcdf, write_geotiff
    from dfpipe.scene import load_scene

    scene = load_scene(args.scene)
    if not scene.get("erodible_bed"):
        raise InputError("the scene has no erodible_bed block", file=args.scene, key="erodible_bed")
    terrain, runout = read_netcdf(args.terrain), read_netcdf(args.runout)
    check_built_for(terrain, scene, args.terrain)
    check_built_for(runout, scene, args.runout, "runout.nc")
    table = bed_budget(scene, terrain, runout, args.terrain, args.runout)
    write_table_csv(table, args.output, float_format="%.6g")
    if args.bed_map:
        bed = terrain.elevation.values - runout.erosion_depth.fillna(0).values
        write_geotiff(args.bed_map, bed, terrain.x.values, terrain.y.values, crs_wkt_of(terrain), "m",
                      "bed elevation after erosion")
    total = table.iloc[-1]
    logging.getLogger("dfpipe.erosion").info(
        "bed budget: %.6g of %.6g m3 eroded (%.1f %%), %d exhausted cells", total.eroded_volume_m3,
        total.available_volume_m3, 100 * total.eroded_fraction, total.exhausted_cells)
    return 0
