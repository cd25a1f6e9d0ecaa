"""``dfpipe calibrate CALIB.yaml --scene SCENE.yaml [--terrain TERRAIN.nc] -o RESULT.yaml [--table SCAN.csv]``,
``... --scan-point I -o POINT.yaml`` (one scan evaluation) and ``... --scan-results POINT.yaml ...`` (continue
from them): docs/calibrate.md."""

from __future__ import annotations

import logging


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "calibrate",
        help="fit runout parameters to observed gauge series or an inundated area",
        description="Fit the runout parameters named in CALIB.yaml (dotted scene keys with bounds) to observed "
        "gauge thickness series and arrival times (CSV) and/or an observed inundated area (GeoTIFF mask) by a "
        "Sobol scan and a bounded refinement, each evaluation a runout; writes the optimum with its uncertainty "
        "(YAML) and every evaluation (CSV). The scan can run one point per job (--scan-point) and the fit "
        "continue from their files (--scan-results). docs/calibrate.md.",
    )
    p.add_argument("calibration", help="calibration YAML (config/schema/calibrate.schema.yaml)")
    p.add_argument("--scene", required=True, help="scene YAML whose runout is calibrated")
    p.add_argument("--terrain", default=None, help="its terrain.nc (default: built from the scene)")
    p.add_argument("-o", "--output", required=True,
                   help="result YAML to write (with --scan-point: the point's file)")
    p.add_argument("--table", default=None, help="CSV of every evaluation (default: RESULT with .csv)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--scan-point", type=int, default=None, metavar="I",
                      help="evaluate only scan point I (0-based) and write its point file to -o")
    mode.add_argument("--scan-results", nargs="+", default=None, metavar="POINT.yaml",
                      help="point files of every scan point: the fit continues from them (no scan runouts)")
    add_common(p)
    p.set_defaults(func=run, output_files=("output", "table"))


def _setup(args):
    """Calibration, scene, observations, terrain and the objective the three modes share."""
    import numpy as np

    from dfpipe.calibrate.observations import read_gauge_csv, read_mask
    from dfpipe.calibrate.runout_objective import RunoutObjective, check_keys
    from dfpipe.calibrate.scan import load_calibration, observation_files
    from dfpipe.errors import InputError
    from dfpipe.scene import load_scene

    cfg = load_calibration(args.calibration)
    scene = load_scene(args.scene)
    check_keys(scene, cfg["parameters"], args.calibration)
    files = observation_files(cfg, args.calibration)
    gauges = mask = None
    if "gauges" in files:
        gauges = read_gauge_csv(files["gauges"])
        known = [g["name"] for g in scene.get("gauges") or []]
        for g in gauges:
            if g not in known:
                raise InputError(f"gauge '{g}' is not a gauge of the scene {args.scene} (has: "
                                 f"{', '.join(known) or 'none'})", file=files["gauges"], key="gauge")
    if args.terrain:
        from dfpipe.io.grid import read_netcdf

        terrain = read_netcdf(args.terrain)
    else:
        from dfpipe.terrain.build import build_terrain

        terrain = build_terrain(scene)
    if "mask" in files:
        from dfpipe.io.grid import crs_wkt_of

        mask = read_mask(files["mask"], terrain["x"].values, terrain["y"].values, crs_wkt_of(terrain))
    names = list(cfg["parameters"])
    bounds = np.array([cfg["parameters"][n] for n in names], dtype=float)
    objective = RunoutObjective(terrain, scene, names, cfg, gauges, mask)
    return cfg, scene, files, names, bounds, objective


def run(args) -> int:
    from dfpipe.calibrate.fit import scan_design
    from dfpipe.calibrate.scan import scan_key

    cfg, scene, files, names, bounds, objective = _setup(args)
    design = scan_design(len(names), cfg["scan_points"], cfg["seed"])
    key = scan_key(cfg, files, scene)
    if args.scan_point is not None:
        return _one_point(args, design, key, names, bounds, objective)
    scan_residuals = None
    if args.scan_results is not None:
        from dfpipe.calibrate.scan import read_points

        points = read_points(args.scan_results, key, design, names)
        scan_residuals = [p["residuals"] for p in points]
        objective.records.extend({**p["parameters"], **p["record"], "objective": p["objective"]} for p in points)
    return _fit_and_write(args, cfg, names, bounds, objective, scan_residuals)


def _one_point(args, design, key, names, bounds, objective) -> int:
    from dfpipe.calibrate.fit import point_in_bounds
    from dfpipe.calibrate.scan import point_record, write_point
    from dfpipe.errors import InputError

    i = args.scan_point
    if not 0 <= i < len(design):
        raise InputError(f"--scan-point {i}: the scan has points 0 to {len(design) - 1} (scan_points rounded "
                         "up to a power of 2)", file=args.calibration, key="scan_points")
    x = point_in_bounds(design[i], bounds)
    residuals = objective(x)
    write_point(args.output, point_record(i, len(design), key, design[i], names, x, residuals,
                                          objective.records[-1]))
    logging.getLogger("dfpipe.calibrate").info(
        "scan point %d of %d: %s: S = %.6g", i, len(design),
        ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, x)), objective.records[-1]["objective"])
    return 0


def _fit_and_write(args, cfg, names, bounds, objective, scan_residuals) -> int:
    import csv
    from pathlib import Path

    import yaml

    from dfpipe.calibrate.fit import fit
    from dfpipe.io.atomic import atomic_path
    from dfpipe.io.csv_output import neutralised_rows

    log = logging.getLogger("dfpipe.calibrate")
    res = fit(objective, names, bounds, scan_points=cfg["scan_points"], method=cfg["method"],
              max_evaluations=cfg["max_evaluations"], max_restarts=cfg["max_restarts"], seed=cfg["seed"],
              hessian_step=cfg["hessian_step"],
              log=log.info, scan_residuals=scan_residuals)
    table = Path(args.table) if args.table else Path(args.output).with_suffix(".csv")
    phases = [r["phase"] for r in res.table]
    rows = [{"evaluation": i + 1, "phase": ph, **rec} for i, (ph, rec) in enumerate(zip(phases, objective.records))]
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with atomic_path(table) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            w.writerows(neutralised_rows(rows))
    out = {"scene": str(args.scene), "calibration": str(args.calibration), **res.summary(),
           "bounds": {n: [float(a), float(b)] for n, (a, b) in zip(names, bounds)},
           "method": cfg["method"], "scan_points": int(sum(p == "scan" for p in phases)),
           "table": str(table),
           "uncertainty": "std_hessian: sqrt(diag(2 s^2 H^-1)), s^2 = S_min / (N - p); range68: evaluated "
                          "points with S - S_min <= s^2 chi2_p(0.683)"}
    best = min(objective.records, key=lambda r: r["objective"])
    out["at_optimum"] = {k: float(v) for k, v in best.items() if k not in names}
    with atomic_path(args.output) as tmp:
        tmp.write_text(yaml.safe_dump(out, sort_keys=False))
    log.info("optimum %s: S = %.6g after %d runouts", ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, res.best)),
             res.objective, len(res.table))
    return 0
