"""Intensity and hazard-zone maps of a single runout, with the ensemble's default class tables:
the map follows the tables' published rules, computed here from the peak maps directly."""

from __future__ import annotations

import numpy as np
import rasterio
import xarray as xr
import yaml

from dfpipe.cli import main

PLANE = {"terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 1.0, "length": 30.0, "width": 8.0},
         "release": [{"box": [2, 2, 6, 6], "thickness": 1.5}],
         "runout": {"time": {"end_time": 1.5, "output_interval": 0.5}, "particles": {"spacing": 0.5}}}


def test_single_run_class_maps_follow_the_rules(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(yaml.safe_dump(PLANE))
    p = str(tmp_path)
    assert main(["terrain", str(scene), "-o", f"{p}/t.nc", "-q"]) == 0
    assert main(["runout", str(scene), "--terrain", f"{p}/t.nc", "-o", f"{p}/r.nc", "-q", "--threads", "1"]) == 0
    with xr.open_dataset(f"{p}/r.nc") as ds:
        h, v = np.nan_to_num(ds.peak_flow_thickness.values), np.nan_to_num(ds.peak_speed.values)
    # Swiss debris-flow intensity (BWW/BRP/BUWAL 1997): high where h > 1 m and v > 1 m/s, else medium where h > 0.01 m
    swiss = np.where((h > 1.0) & (v > 1.0), 1, np.where(h > 0.01, 2, 0))
    # Austrian hazard zones: red where h > 0.7 m, yellow where h > 0.01 m
    austria = np.where(h > 0.7, 1, np.where(h > 0.01, 2, 0))
    for scheme, expected in (("swiss_debris_flow", swiss), ("austrian_hazard_zone", austria)):
        out = f"{p}/{scheme}.tif"
        assert main(["intensity", str(scene), "--runout", f"{p}/r.nc", "--scheme", scheme, "-o", out, "-q"]) == 0
        with rasterio.open(out) as src:
            got = src.read(1)
        assert np.array_equal(got, expected), scheme
        assert (expected == 1).any() and (expected == 2).any()
    assert main(["intensity", str(scene), "--runout", f"{p}/r.nc", "--scheme", "nope", "-o", f"{p}/x.tif", "-q"]) == 2
