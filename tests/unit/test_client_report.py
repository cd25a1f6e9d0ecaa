"""What a client report says and leaves out, and what a run shows on screen.

- report.benchmarks: summary (the default) puts one row per solver in the report and the full
  benchmark pages in validation.html beside it; full puts them in the report;
- key results state a runout cut short at its end time, gauges never reached, ensemble members cut
  short and the ensemble's headline probabilities;
- with --log the terminal gets the progress lines, warnings and errors, the file the full record
  (the error line included).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
import yaml

from dfpipe.ensemble.aggregate import cut_short
from dfpipe.report import build_report
from dfpipe.report.sections import summary
from dfpipe.report.study import Study

PLANE = {"terrain": {"source": "inclined_plane", "slope_deg": 30.0, "length": 20.0, "width": 8.0, "cell_size": 1.0},
         "release": [{"box": [1.0, 1.0, 5.0, 7.0], "thickness": 0.5}]}


def _bench(tmp_path):
    bench = tmp_path / "bench"
    bench.mkdir()
    (bench / "runout_dambreak.csv").write_text("case,cells,wall_s,L1_error\nd,100,0.5,0.1\nd,400,2.0,0.05\n")
    (bench / "runout_dambreak.md").write_text("# Dam break against Ritter\n\n| a |\n")
    (bench / "reservoir_tank.csv").write_text("case,l0,wall_s,rms_error\nt,0.04,1,0.01\nt,0.02,4,0.004\n")
    return bench


@pytest.mark.parametrize("mode", ["summary", "full", "none"])
def test_benchmark_pages_only_where_asked(mode, tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump({"study": "client", "scenes": ["nothing"],
                                      "report": {"benchmarks_dir": str(_bench(tmp_path)), "benchmarks": mode}}))
    out = tmp_path / "out" / "report.html"
    build_report([config], tmp_path / "results", out)
    page = out.read_text()
    validation = out.with_name("validation.html")
    assert ('id="benchmark-runout_dambreak"' in page) == (mode == "full")
    assert ('id="validation"' in page) == (mode == "summary")
    assert validation.is_file() == (mode == "summary")
    if mode == "summary":
        assert 'href="validation.html"' in page and "Dam break against Ritter" in page
        assert "runout (shallow-water SPH)" in page and "reservoir (MPS)" in page
        assert 'id="benchmark-runout_dambreak"' in validation.read_text()


def _study(tmp_path) -> Study:
    return Study(config_files=[], config={"scenes": ["s"]}, results=tmp_path / "results")


def test_key_results_warn_of_a_run_cut_short_and_gauges_never_reached(tmp_path):
    study = _study(tmp_path)
    path = study.runout("s")
    path.parent.mkdir(parents=True)
    q = np.array([[0.0, 0.0, 0.0], [0.0, 1.5, 0.2]])
    xr.Dataset({"gauge_discharge": (("gauge", "time"), q)}, coords={"gauge": ["fan", "channel"], "time": [0., 1., 2.]},
               attrs={"stop_reason": "end_time"}).to_netcdf(path)
    text = " | ".join(summary.runout_warnings(study, "s"))
    assert "still moving at its end time (2 s)" in text
    assert "never reached gauge fan" in text and "channel" not in text


def test_key_results_state_ensemble_members_cut_short_and_headlines(tmp_path):
    study = _study(tmp_path)
    path = study.scene_dir("s") / "ensemble" / "ensemble.nc"
    path.parent.mkdir(parents=True)
    p = np.zeros((1, 3, 4))
    p[0, 1, 1:3] = [0.5, 1.0]
    p[0, 2, 3] = 0.25
    xr.Dataset({"probability_peak_flow_thickness": (("threshold_pft", "y", "x"), p)},
               coords={"threshold_pft": ("threshold_pft", [0.5], {"units": "m"}), "y": [20., 10., 0.],
                       "x": [0., 10., 20., 30.]},
               attrs={"members": 8, "members_cut_short": 2, "members_cut_short_names": "m0003 m0007"}).to_netcdf(path)
    lines = summary.ensemble_headlines(study, "s")
    assert any("2 of 8 ensemble members" in w and "m0003 m0007" in w for w in lines)
    assert any(">= 50 % over 200 m2 and > 0 over 300 m2" in w for w in lines), lines


def test_cut_short_members_are_the_ones_that_reached_end_time():
    rows = [{"member": "m0000", "stop_reason": "at rest"}, {"member": "m0001", "stop_reason": "end_time"},
            {"member": "m0002", "stop_reason": "all material left the terrain"}]
    assert cut_short(rows) == ["m0001"]


def test_terminal_shows_progress_warnings_and_errors_the_log_everything(tmp_path, capsys):
    from dfpipe.cli import main

    (tmp_path / "s.yaml").write_text(yaml.safe_dump(PLANE))
    log = tmp_path / "terrain.log"
    assert main(["terrain", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "t.nc"), "--log", str(log)]) == 0
    err = capsys.readouterr().err
    assert " INFO " not in err and " INFO " in log.read_text()
    bad = dict(PLANE, release=[{"box": [5.0, 1.0, 1.0, 7.0], "thickness": 0.5}])
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(bad))
    assert main(["terrain", str(tmp_path / "bad.yaml"), "-o", str(tmp_path / "b.nc"), "--log", str(log)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "inverted" in err[0]
    assert "exit 2: error:" in log.read_text() and "inverted" in log.read_text()
