"""``dfpipe resolution SCENE --terrain T.nc --runout R.nc --fine-terrain T2.nc --fine-runout R2.nc -o check.yaml``"""

from __future__ import annotations

import logging


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "resolution",
        help="compare a runout with its refined rerun (the resolution check)",
        description="Compare the runout of a scene with the same runout at cell size and particle spacing divided "
        "by resolution_check.factor (made by `dfpipe terrain --refine N` and `dfpipe runout --refine N`): reach, "
        "inundated area, largest and whole peak maps, gauge series, run times; each change against "
        "resolution_check.tolerance. Writes a YAML document (docs/runout.md, 'Resolution check').",
    )
    p.add_argument("scene", help="scene YAML file (its resolution_check block, else the schema's defaults)")
    p.add_argument("--terrain", required=True, help="terrain.nc of the coarse run")
    p.add_argument("--runout", required=True, help="runout.nc of the coarse run")
    p.add_argument("--fine-terrain", required=True, help="terrain.nc made with --refine")
    p.add_argument("--fine-runout", required=True, help="runout.nc made with --refine")
    p.add_argument("-o", "--output", required=True, help="check YAML to write")
    add_common(p)
    p.set_defaults(func=run, output_files=("output",))


def run(args) -> int:
    import yaml

    from dfpipe.bookkeeping import check_built_for
    from dfpipe.io.atomic import write_text_atomic
    from dfpipe.io.grid import read_netcdf
    from dfpipe.resolution.compare import compare
    from dfpipe.resolution.refine import check_settings, refined
    from dfpipe.scene import load_scene

    log = logging.getLogger("dfpipe.resolution")
    scene = load_scene(args.scene)
    block = check_settings(scene)
    fine_scene = refined(scene, block["factor"])
    terrain, fine_terrain = read_netcdf(args.terrain), read_netcdf(args.fine_terrain)
    check_built_for(terrain, scene, args.terrain)
    check_built_for(fine_terrain, fine_scene, args.fine_terrain)
    coarse, fine = read_netcdf(args.runout), read_netcdf(args.fine_runout)
    check_built_for(coarse, scene, args.runout, "runout.nc")
    check_built_for(fine, fine_scene, args.fine_runout, "runout.nc")
    doc = compare(coarse, fine, terrain, fine_terrain, factor=block["factor"], tolerance=block["tolerance"],
                  inundation_thickness=block["inundation_thickness"])
    doc = {"scene": scene["name"], **doc}
    write_text_atomic(args.output, yaml.safe_dump(doc, sort_keys=False))
    (log.info if doc["within_tolerance"] else log.warning)("resolution check of %s: %s", scene["name"], doc["verdict"])
    return 0
