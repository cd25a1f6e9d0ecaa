"""Hazard levels from scenarios with return periods: the matrix lookup per scenario and the highest
level over scenarios, against cells worked out by hand from the Swiss diagram as the module states it;
the command on GeoTIFF class maps; the workflow job only with a hazard_matrix block."""

from __future__ import annotations

import numpy as np
import pytest
import rasterio
import yaml

from dfpipe.errors import InputError
from dfpipe.intensity.hazard import LEVELS, hazard_map, probability_class, scenario_levels

SWISS = ["high", "medium"]  # the Swiss debris-flow table's classes (1 high, 2 medium, 0 none)
RED, BLUE, YW = LEVELS.index("red"), LEVELS.index("blue"), LEVELS.index("yellow-white")


def test_probability_classes():
    assert [probability_class(t) for t in (1, 30, 31, 100, 300, 301, 1e4)] == [0, 0, 1, 1, 2, 3, 3]
    with pytest.raises(InputError):
        probability_class(0.0)


def test_levels_per_scenario_and_over_scenarios():
    frequent = np.array([[0, 2, 1]])  # none, medium, high at 30 y
    rare = np.array([[2, 1, 0]])  # medium, high, none at 300 y
    assert scenario_levels(frequent, SWISS, 30).tolist() == [[0, RED, RED]]
    assert scenario_levels(rare, SWISS, 300).tolist() == [[BLUE, RED, 0]]
    assert scenario_levels(rare, SWISS, 1000).tolist() == [[YW, YW, 0]]
    assert hazard_map([(frequent, SWISS, 30), (rare, SWISS, 300)]).tolist() == [[BLUE, RED, RED]]
    with pytest.raises(InputError, match="not a row"):
        scenario_levels(frequent, ["extreme"], 30)
    with pytest.raises(InputError, match="grids differ"):
        hazard_map([(frequent, SWISS, 30), (np.zeros((2, 2)), SWISS, 100)])


def _class_map(path, values):
    from dfpipe.io.grid import write_geotiff

    x, y = np.array([5.0, 15.0, 25.0]), np.array([5.0])
    write_geotiff(path, np.asarray(values, np.float32), x, y, None, "1",
                  "swiss_debris_flow class (1 = first): high: ...; medium: ...")


def test_hazard_command(tmp_path):
    from dfpipe.cli import main

    for scene, values in (("q30", [[0, 2, 1]]), ("q300", [[2, 1, 0]])):
        (tmp_path / "results" / scene / "intensity").mkdir(parents=True)
        _class_map(tmp_path / "results" / scene / "intensity" / "swiss_debris_flow.tif", values)
    cfg = tmp_path / "study.yaml"
    cfg.write_text(yaml.safe_dump({"study": "h", "scenes": ["q30", "q300"], "hazard_matrix": {
        "scenarios": [{"scene": "q30", "return_period_years": 30}, {"scene": "q300", "return_period_years": 300}]}}))
    out = tmp_path / "hazard.tif"
    assert main(["hazard", "--config", str(cfg), "--results", str(tmp_path / "results"), "-o", str(out), "-q"]) == 0
    with rasterio.open(out) as src:
        assert src.read(1).tolist() == [[BLUE, RED, RED]]
    doc = yaml.safe_load(out.with_suffix(".yaml").read_text())
    assert doc["area_m2"]["red"] == 200.0 and doc["area_m2"]["blue"] == 100.0


def test_workflow_job_only_with_the_block(tmp_path):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "workflow"))
    from smk import copy_workflow, dry_run_jobs

    plane = {"terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 2.0, "length": 20.0, "width": 8.0},
             "release": [{"box": [2, 2, 6, 6], "thickness": 1.0}]}
    study = {"report": {"enabled": False}, "hazard_matrix": {"scenarios": [
        {"scene": "a", "return_period_years": 30}, {"scene": "b", "return_period_years": 100}]}}
    wd = copy_workflow(tmp_path, {"a": plane, "b": plane}, study)
    assert dry_run_jobs(wd)["hazard_map"] == 1
    (wd / "config" / "config.yaml").write_text(yaml.safe_dump({"study": "t", "scenes": ["a", "b"],
                                                               "report": {"enabled": False}}))
    assert "hazard_map" not in dry_run_jobs(wd)
