"""A small study end to end through Snakemake in a temporary folder."""

import numpy as np
import pytest
import rasterio
import xarray as xr
from smk import copy_workflow, snakemake

pytestmark = pytest.mark.workflow

SCENE = {
    "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 1.0, "length": 40.0, "width": 10.0},
    "release": [{"box": [2, 3, 6, 7], "thickness": 1.0}],
    "erodible_bed": {"areas": [{"box": [8, 0, 30, 10], "depth": 0.05}], "friction_angle_deg": 20.0},
    "gauges": [{"name": "mid", "line": [[20, 0], [20, 10]]}],
    "runout": {"time": {"end_time": 4.0, "output_interval": 1.0}, "particles": {"spacing": 0.5}},
}


def test_small_study_runs_end_to_end(tmp_path):
    wd = copy_workflow(tmp_path, {"tiny": SCENE})
    r = snakemake(wd)
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    res = wd / "results" / "tiny"
    terrain = xr.open_dataset(res / "terrain.nc")
    assert np.allclose(terrain.slope, 30.0, atol=1e-9)
    runout = xr.open_dataset(res / "runout.nc")
    # conservation law: flow + outflow - initial = eroded, at every output time
    v0 = float(runout.flow_volume[0])
    balance = runout.flow_volume + runout.outflow_volume - v0 - runout.eroded_volume
    assert float(abs(balance).max()) <= 1e-9 * v0
    with rasterio.open(res / "maps" / "peak_flow_thickness.tif") as src:
        assert src.crs is not None and src.read(1).max() > 0
    assert (res / "bed_budget.csv").exists()
    assert (wd / "logs" / "tiny" / "runout.log").stat().st_size > 0
    assert (res / "benchmarks" / "runout.tsv").exists()
    again = snakemake(wd, "-n")
    assert "Nothing to be done" in again.stdout + again.stderr
