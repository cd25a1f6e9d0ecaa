"""``dfpipe runout SCENE.yaml --terrain TERRAIN.nc -o RUNOUT.nc [--maps DIR] [--particles FILE.nc]``."""

from __future__ import annotations

import logging


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "runout",
        help="shallow-water SPH runout with entrainment on a terrain.nc",
        description="Run the debris-flow runout of a scene on its terrain (from `dfpipe terrain`) and write "
        "runout.nc (CF netCDF on the terrain grid) and GeoTIFF hazard maps. Options: the scene's runout "
        "block (docs/runout.md).",
    )
    p.add_argument("scene", help="scene YAML file")
    p.add_argument("--terrain", required=True, help="terrain.nc written by `dfpipe terrain`")
    p.add_argument("-o", "--output", required=True, help="runout.nc to write")
    p.add_argument("--maps", default=None, help="folder for the GeoTIFF maps (<quantity>.tif)")
    p.add_argument("--particles", default=None,
                   help="also write the particles (position, velocity, volume, thickness, depth) at every "
                   "output time to this netCDF (CF point data, docs/runout.md)")
    p.add_argument("--refine", type=int, default=1, metavar="N",
                   help="particle spacing divided by N, on a terrain made with `dfpipe terrain --refine N` "
                        "(the resolution check's finer run; default 1)")
    add_common(p)
    p.set_defaults(func=run, output_files=("output",), output_dirs=("maps",))


def run(args) -> int:
    from dfpipe.bookkeeping import DIGEST_ATTR, SCENE_ATTR, check_built_for
    from dfpipe.io.fields import read_fields
    from dfpipe.runout.simulate import simulate
    from dfpipe.scene import load_scene

    log = logging.getLogger("dfpipe.runout")
    scene = load_scene(args.scene)
    if args.refine != 1:
        from dfpipe.resolution.refine import refined

        scene = refined(scene, args.refine)
    terrain = read_fields(args.terrain)  # netCDF4 alone: xarray is imported after the run, for writing
    check_built_for(terrain, scene, args.terrain)
    result = simulate(terrain, scene, progress=logging.getLogger("dfpipe.progress.runout").info,
                      snapshots=bool(args.particles), terrain_file=args.terrain)
    ds = result.dataset
    if DIGEST_ATTR in terrain.attrs:  # the terrain's record travels on: the reservoir checks its --inflow
        ds.attrs[SCENE_ATTR], ds.attrs[DIGEST_ATTR] = terrain.attrs[SCENE_ATTR], terrain.attrs[DIGEST_ATTR]
    from dfpipe.io.grid import crs_wkt_of, write_netcdf
    from dfpipe.runout.output import particles_dataset, write_maps, write_particles

    crs = crs_wkt_of(terrain)
    if args.maps:
        write_maps(ds, args.maps, crs)  # maps and particles first: runout.nc is the rule's completion marker
    if args.particles:
        write_particles(particles_dataset(result.snapshots, str(scene["name"])), args.particles, crs,
                        title=f"dfpipe runout particles of scene {scene['name']}")
    write_netcdf(ds, args.output, crs, title=f"dfpipe runout of scene {scene['name']}")
    v0 = ds.attrs["initial_volume"]
    log.info("stopped (%s) at t = %.2f s after %d steps; volume %.6g -> %.6g m3, eroded %.6g m3, outflow %.6g m3",
             ds.attrs["stop_reason"], float(ds["time"][-1]), ds.attrs["steps"], v0,
             float(ds["flow_volume"][-1]), float(ds["eroded_volume"][-1]), float(ds["outflow_volume"][-1]))
    if ds.attrs["stop_reason"] == "end_time" and scene["runout"]["stop_at_rest"]["enabled"]:
        log.warning("the flow was still moving at runout.time.end_time = %g s: its peak maps, reach and deposit "
                    "are of a flow cut short; raise runout.time.end_time", float(ds["time"][-1]))
    return 0
