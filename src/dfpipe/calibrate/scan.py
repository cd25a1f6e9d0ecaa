"""Scan points evaluated one job each: the calibration file, the scan key, the point files.

A point file (YAML, written atomically) holds what the refinement needs of one scan evaluation
(docs/calibrate.md, "Scan point files"):

| key | unit | meaning |
|---|---|---|
| `kind` | - | ``dfpipe calibrate scan point`` |
| `point`, `points` | - | index i of the point (0-based) and the scan's size |
| `scan_key` | - | digest of everything the evaluation depends on (see :func:`scan_key`) |
| `u` | - | the point in coordinates scaled to [0, 1], one per parameter |
| `parameters` | each key's own unit | the parameter values the runout ran with |
| `residuals` | - | the residual vector (its sum of squares is the objective) |
| `objective` | - | sum of the squared residuals (.inf for a runout that stopped) |
| `record` | as named | `<gauge>_arrival_s` (s), `<gauge>_peak_m` (m), `tp_m2`, `fp_m2`, `fn_m2` (m2) |

Floats are written by ``repr`` (YAML keeps every bit), so the refinement continued from the files
is the one the in-process scan would have run.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from dfpipe.errors import InputError

KIND = "dfpipe calibrate scan point"
# The keys of a calibration file that the scan's evaluations depend on (not method,
# max_evaluations, max_restarts, hessian_step: those only steer the refinement after the scan).
SCAN_KEYS = ("parameters", "observations", "weights", "threshold_m", "scan_points", "seed")


def load_calibration(path: str) -> dict:
    """The validated calibration file (defaults filled); bad file: InputError naming it."""
    from dfpipe.scene import read_yaml, validate

    raw = read_yaml(path)
    if not isinstance(raw, dict):
        raise InputError("a calibration file must be a YAML mapping", file=str(path))
    return validate(raw, "calibrate.schema.yaml", path)


def observation_files(cfg: dict, path: str) -> dict[str, str]:
    """The observation files a calibration reads ({"gauges": csv, "mask": tif}), resolved as the CLI does."""
    from dfpipe.scene import resolve_path

    return {k: str(resolve_path({"_file": str(path)}, v)) for k, v in cfg["observations"].items() if v}


def _digest(obj) -> str:
    text = json.dumps(obj, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def scan_settings_digest(cfg: dict) -> str:
    """Digest of the calibration keys the scan depends on (the workflow's rerun trigger of the point jobs)."""
    return _digest({k: cfg.get(k) for k in SCAN_KEYS})


def settings_digest(cfg: dict) -> str:
    """Digest of every key of a (validated) calibration (the rerun trigger of the gather job)."""
    return _digest(cfg)


def scan_key(cfg: dict, obs_files: dict[str, str], scene: dict) -> str:
    """What a point's evaluation depends on: the scan keys, the observation files' contents and the
    scene blocks of the terrain and the runout. A point file with another key is from another scan."""
    from dfpipe.bookkeeping import block_digest

    contents = {k: hashlib.sha256(Path(p).read_bytes()).hexdigest() for k, p in sorted(obs_files.items())}
    return _digest({"scan": scan_settings_digest(cfg), "observations": contents,
                    "terrain": block_digest(scene, "terrain"), "runout": block_digest(scene, "runout")})


def point_record(index: int, points: int, key: str, u: np.ndarray, names: list[str], x: np.ndarray,
                 residuals: np.ndarray, record: dict) -> dict:
    r = [float(v) for v in np.asarray(residuals, dtype=float)]
    objective = float(record["objective"]) if "objective" in record else (
        float(np.sum(np.square(r))) if all(math.isfinite(v) for v in r) else math.inf)
    return {"kind": KIND, "point": int(index), "points": int(points), "scan_key": key,
            "u": [float(v) for v in u], "parameters": {n: float(v) for n, v in zip(names, x)},
            "residuals": r, "objective": objective,
            "record": {k: float(v) for k, v in record.items() if k not in names and k != "objective"}}


def write_point(path: str, rec: dict) -> None:
    import yaml

    from dfpipe.io.atomic import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(yaml.safe_dump(rec, sort_keys=False))


def read_points(paths: list[str], key: str, design: np.ndarray, names: list[str]) -> list[dict]:
    """The point files of one scan, in point order; a file of another scan, a missing or repeated
    point, or a point off the design is an InputError naming the file and the key."""
    from dfpipe.scene import read_yaml

    by_index: dict[int, dict] = {}
    for path in paths:
        try:
            rec = read_yaml(path)
        except InputError as exc:
            raise InputError(f"cannot read a scan point file ({exc.message})", file=str(path)) from None
        if not isinstance(rec, dict) or rec.get("kind") != KIND:
            raise InputError(f"not a scan point file (kind is not '{KIND}')", file=str(path), key="kind")
        if rec.get("scan_key") != key:
            raise InputError("written for another scan (other calibration keys, observations or scene "
                             f"blocks): scan_key {rec.get('scan_key')} != {key}", file=str(path), key="scan_key")
        i = rec.get("point")
        if not isinstance(i, int) or not 0 <= i < len(design) or rec.get("points") != len(design):
            raise InputError(f"point {i} of {rec.get('points')} is not a point of this scan of {len(design)}",
                             file=str(path), key="point")
        if i in by_index:
            raise InputError(f"point {i} given twice", file=str(path), key="point")
        if list(rec.get("parameters") or {}) != names or rec.get("u") != [float(v) for v in design[i]]:
            raise InputError(f"point {i} is not the scan's point {i} (parameters or u differ)", file=str(path),
                             key="u")
        rec["_file"] = str(path)
        by_index[i] = rec
    missing = [i for i in range(len(design)) if i not in by_index]
    if missing:
        raise InputError(f"scan points missing: {', '.join(map(str, missing))} (the scan has {len(design)})",
                         file=str(paths[0]) if paths else None, key="point")
    return [by_index[i] for i in range(len(design))]
