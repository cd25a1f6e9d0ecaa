"""`dfpipe terrain SCENE.yaml -o terrain.nc`"""

from __future__ import annotations

import logging
import time


def add_parser(sub) -> None:
    from dfpipe.cli import add_common

    p = sub.add_parser(
        "terrain",
        help="ingest the scene's terrain onto its grid (slope, normal, curvature, release, bed, gauges)",
        description="Read the scene's terrain (GeoTIFF, ESRI ASCII grid with .prj, netCDF, or a synthetic "
        "generator), check its CRS, fill small NODATA holes, crop and resample to the scene's extent and "
        "cell size, derive slope/aspect/normal/curvature and rasterise the release areas, erodible bed, "
        "gauge lines and reservoir footprint. Writes CF-1.8 netCDF.",
    )
    p.add_argument("scene", help="scene YAML file (see docs/scenes.md)")
    p.add_argument("-o", "--output", required=True, help="output netCDF (written atomically)")
    p.add_argument("--geotiff", default=None, help="also write the elevation as GeoTIFF here")
    p.add_argument("--refine", type=int, default=1, metavar="N",
                   help="cell size divided by N (the resolution check's finer run; default 1)")
    add_common(p)
    p.set_defaults(func=run, output_files=("output",))


def run(args) -> int:
    from dfpipe.bookkeeping import terrain_record
    from dfpipe.io.grid import write_geotiff, write_netcdf
    from dfpipe.scene import load_scene
    from dfpipe.terrain import build_terrain

    log = logging.getLogger("dfpipe.terrain")
    t0 = time.perf_counter()
    scene = load_scene(args.scene)
    if args.refine != 1:
        from dfpipe.resolution.refine import refined

        scene = refined(scene, args.refine)
    ds = build_terrain(scene)
    ds.attrs.update(terrain_record(scene))  # later stages refuse this file for another scene
    wkt = ds.attrs.pop("crs_wkt")
    write_netcdf(ds, args.output, wkt, title=f"dfpipe terrain of scene {scene['name']}")
    if args.geotiff:
        write_geotiff(args.geotiff, ds["elevation"].values, ds.x.values, ds.y.values, wkt, "m", "elevation")
    ny, nx = ds["elevation"].shape
    log.info("terrain %s: %d x %d cells of %.4g m, release %.6g m3, %.2f s", args.output, nx, ny,
             ds.attrs["cell_size"], float((ds.release_thickness / ds.normal_z.fillna(1)).sum()) * ds.attrs["cell_size"] ** 2,
             time.perf_counter() - t0)
    return 0
