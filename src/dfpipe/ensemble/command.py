"""``dfpipe ensemble sample|member|aggregate``: member table, one member's runout, hazard maps."""

from __future__ import annotations

import argparse
import logging


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "ensemble", help="runout ensembles: member table, member runs, probability and intensity maps",
        description="Probabilistic runout from a scene's ensemble block (docs/ensemble.md): the member table, "
        "one member's runout (peak maps and AvaFrame-named peak files) and the streaming aggregation into "
        "probability, percentile and intensity-class maps.")
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    samples_help = ("rheology parameters.nc with the joint (tau_y, eta_B) samples (default the block's "
                    "bingham_samples path)")

    s = sub.add_parser("sample", help="write the member table (every member's parameter values)")
    s.add_argument("scene", help="scene YAML with an ensemble block")
    s.add_argument("--parameters", default=None, help=samples_help)
    s.add_argument("-o", "--output", required=True, help="member table CSV")
    add_common(s)
    s.set_defaults(func=run, output_files=("output",))

    m = sub.add_parser("member", help="run one member's runout and write its member file")
    m.add_argument("scene", help="scene YAML with an ensemble block")
    m.add_argument("--terrain", required=True, help="terrain.nc of the scene (dfpipe terrain)")
    m.add_argument("--member", required=True, help="member name (m0000, m0001, ...) or index")
    m.add_argument("--parameters", default=None, help=samples_help)
    m.add_argument("--table", default=None,
                   help="member table CSV (dfpipe ensemble sample) to take the member's values from; without it "
                   "they are drawn again from the scene's block")
    m.add_argument("-o", "--output", required=True, help="member netCDF (peak maps, class maps, values)")
    m.add_argument("--peak-files", default=None,
                   help="folder for AvaFrame-named peak files <scene>_<member>_{ppr,pft,pfv}.tif")
    add_common(m)
    m.set_defaults(func=run, output_files=("output",), output_dirs=("peak_files",))

    a = sub.add_parser("aggregate", help="stream member files into probability, percentile and class maps")
    a.add_argument("scene", help="scene YAML with an ensemble block")
    a.add_argument("members", nargs="+", metavar="MEMBER.nc", help="member files (dfpipe ensemble member)")
    a.add_argument("-o", "--output", required=True, help="ensemble netCDF (CF-1.8)")
    a.add_argument("--maps", default=None, help="folder for the GeoTIFF maps")
    a.add_argument("--table", default=None, help="CSV of every member's values and run statistics")
    add_common(a)
    a.set_defaults(func=run, output_files=("output", "table"), output_dirs=("maps",))


def _scene(path: str) -> dict:
    from dfpipe.errors import InputError
    from dfpipe.scene import load_scene

    scene = load_scene(path)
    if not scene.get("ensemble"):
        raise InputError("the scene has no ensemble block", file=path, key="ensemble")
    return scene


def _samples(scene: dict, path: str | None) -> tuple[dict | None, str | None]:
    from dfpipe.ensemble.sampling import read_samples
    from dfpipe.scene import resolve_path

    block = scene["ensemble"]
    if not block.get("bingham_samples"):
        return None, None
    path = path or str(resolve_path(scene, block["bingham_samples"]))
    return read_samples(path), path


def run(args: argparse.Namespace) -> int:
    log = logging.getLogger("dfpipe.ensemble")
    scene = _scene(args.scene)
    if args.action == "sample":
        from dfpipe.ensemble.output import write_table
        from dfpipe.ensemble.sampling import member_table, parameters_of

        parameters_of(scene)
        samples, _ = _samples(scene, args.parameters)
        df = member_table(scene, samples)
        write_table(df.to_dict("records"), args.output, exact=True)
        log.info("%d members of scene %s (%s sampler) -> %s", len(df), scene["name"], scene["ensemble"]["sampler"],
                 args.output)
        return 0
    if args.action == "member":
        from dfpipe.ensemble.member import run_member
        from dfpipe.ensemble.output import write_member
        from dfpipe.ensemble.sampling import member_index
        from dfpipe.io.grid import crs_wkt_of, read_netcdf

        # with a table the joint Bingham values are in it: parameters.nc is not read
        samples = None if args.table else _samples(scene, args.parameters)[0]
        index = member_index(args.member) if not args.member.isdigit() else int(args.member)
        terrain = read_netcdf(args.terrain)
        ds = run_member(scene, terrain, index, samples, terrain_file=args.terrain,
                        progress=logging.getLogger("dfpipe.progress.ensemble").info,
                        table=args.table)
        write_member(ds, args.output, crs_wkt_of(terrain), args.peak_files)
        log.info("member %s: %s at t = %.2f s after %d steps (%.1f s solver time)", ds.attrs["member"],
                 ds.attrs["stop_reason"], ds.attrs["final_time"], ds.attrs["steps"], ds.attrs["solver_wall_time_s"])
        return 0
    from dfpipe.ensemble.aggregate import aggregate
    from dfpipe.ensemble.output import write_maps, write_table
    from dfpipe.io.grid import write_netcdf

    block = scene["ensemble"]
    ds, rows, crs = aggregate(block, list(args.members),
                                progress=logging.getLogger("dfpipe.progress.ensemble").info)
    if args.maps:
        write_maps(ds, block, args.maps, crs)
    if args.table:
        write_table(rows, args.table)
    write_netcdf(ds, args.output, crs, title=f"dfpipe runout ensemble of scene {scene['name']}")
    log.info("%d members aggregated -> %s", ds.attrs["members"], args.output)
    if ds.attrs["members_cut_short"]:
        names = ds.attrs["members_cut_short_names"].split()
        log.warning("%d of %d members reached runout.time.end_time still moving (%s%s): their footprints, and "
                    "the probability maps they enter, are of flows cut short; raise runout.time.end_time",
                    len(names), ds.attrs["members"], ", ".join(names[:8]), ", ..." if len(names) > 8 else "")
    return 0
