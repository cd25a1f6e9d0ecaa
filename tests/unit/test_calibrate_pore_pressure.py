"""Calibration on basal pore pressure: the optional pore_pressure_kpa column of the observations, its
residuals (weights.pore_pressure), and the runout objective reading gauge_pore_pressure."""

import math

import numpy as np
import pytest

from dfpipe.calibrate.objective import gauge_residuals
from dfpipe.calibrate.observations import read_gauge_csv
from dfpipe.errors import InputError


def test_the_column_is_optional_and_empty_cells_are_no_observation(tmp_path):
    p = tmp_path / "obs.csv"
    p.write_text("gauge,time_s,thickness_m,pore_pressure_kpa\n"
                 "a,0.0,0.0,\n" "a,1.0,0.2,2.5\n" "a,2.0,0.1,1.0\n" "b,1.0,0.3,\n")
    obs = read_gauge_csv(p)
    assert np.array_equal(np.isnan(obs["a"].pore_pressure), [True, False, False])
    assert obs["a"].pore_pressure[1] == 2.5 and np.isnan(obs["b"].pore_pressure).all()
    p.write_text("gauge,time_s,thickness_m\na,0.0,0.1\n")
    assert read_gauge_csv(p)["a"].pore_pressure is None


@pytest.mark.parametrize("value", ["x", "inf", "nan"])
def test_a_bad_pore_pressure_names_the_column(tmp_path, value):
    p = tmp_path / "obs.csv"
    p.write_text(f"gauge,time_s,thickness_m,pore_pressure_kpa\na,0.0,0.1,{value}\n")
    with pytest.raises(InputError) as err:
        read_gauge_csv(p)
    assert err.value.key == "pore_pressure_kpa" and "line 2" in err.value.message


def test_pore_pressure_residuals(tmp_path):
    p = tmp_path / "obs.csv"
    p.write_text("gauge,time_s,thickness_m,weight,pore_pressure_kpa\n"
                 "a,0.0,0.0,1,\n" "a,1.0,0.2,1,2.0\n" "a,2.0,0.1,4,1.0\n")
    obs = read_gauge_csv(p)
    t = np.array([0.0, 1.0, 2.0])
    h = {"a": np.array([0.0, 0.2, 0.1])}
    ps = {"a": np.array([0.0, 1.0, 1.5])}
    r = gauge_residuals(t, h, obs, 1.0, 0.0, 0.01, ps, 2.0)
    # thickness residuals are 0; pore pressure: sqrt(2 w / 2) (sim - obs) / 2
    pp = r[np.abs(r) > 0]
    assert pp == pytest.approx([math.sqrt(1.0) * (1.0 - 2.0) / 2.0, math.sqrt(4.0) * (1.5 - 1.0) / 2.0])
    assert r.size == 3 + 2
    assert gauge_residuals(t, h, obs, 1.0, 0.0, 0.01, ps, 0.0).size == 3  # weight 0: no pore-pressure rows


def test_the_runout_objective_fits_the_gauge_pore_pressure():
    from dfpipe.calibrate.observations import GaugeSeries
    from dfpipe.calibrate.runout_objective import RunoutObjective
    from dfpipe.runout.cases import inclined_plane
    from dfpipe.scene import validate

    terrain = inclined_plane(30.0, length=20.0, width=6.0, cell=0.5, release_length=6.0, h0=0.5)
    xg = 10.0 * math.cos(math.radians(30.0))
    scene = {"name": "pp", "gauges": [{"name": "g", "line": [[xg, -3.0], [xg, 3.0]]}],
             "runout": validate({"friction": {"friction_angle_deg": 20.0, "manning_n": 0.0},
                                 "pore_pressure": {"model": "evolving", "initial_ratio": 0.5},
                                 "time": {"end_time": 2.0, "output_interval": 0.25},
                                 "particles": {"spacing": 0.5}}, "runout.schema.yaml", "t")}
    tt = np.arange(0.0, 2.01, 0.25)
    obs = {"g": GaugeSeries(tt, np.zeros_like(tt), np.ones_like(tt), np.full(tt.size, 1.0))}
    cfg = validate({"parameters": {"runout.pore_pressure.initial_ratio": [0.0, 0.9]}, "observations": {"gauges": "x"},
                    "weights": {"thickness": 0.0, "arrival": 0.0}}, "calibrate.schema.yaml", "t")
    obj = RunoutObjective(terrain, scene, ["runout.pore_pressure.initial_ratio"], cfg, gauges=obs)
    r_low, r_high = obj([0.1]), obj([0.9])
    assert r_low.size == tt.size
    peak_low, peak_high = (rec["g_peak_pore_pressure_kpa"] for rec in obj.records)
    assert 0.0 < peak_low < peak_high  # the gauge sees the ratio the material was released with
    assert not np.array_equal(r_low, r_high)
