"""``dfpipe rheology`` end to end on the shipped synthetic example, and its failure mode."""

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from dfpipe.cli import main

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "resources" / "rheology" / "atami_synthetic_viscometer.csv"


def _study(tmp_path, data, **extra):
    block = {"data": str(data), "multistart": 0, "samples": 2000, **extra}
    p = tmp_path / "study.yaml"
    p.write_text(yaml.safe_dump({"scenes": ["none"], "rheology": block}), encoding="utf-8")
    return p


def test_cli_writes_every_output(tmp_path):
    out = tmp_path / "out"
    assert main(["rheology", str(_study(tmp_path, EXAMPLE, compare_presets=["glenwood_4"])), "-o", str(out),
                 "-q"]) == 0
    fits = pd.read_csv(out / "fits.csv")
    assert len(fits) == 8 * 4 * 3  # samples x models x conversions
    assert set(fits.groupby(["sample", "conversion"])["rank"].apply(tuple).map(sorted).map(tuple)) == {(1, 2, 3, 4)}
    laws = yaml.safe_load((out / "laws.yaml").read_text())
    assert laws["tau_y"]["beta_e"] == laws["tau_y"]["beta10"] * np.log(10)
    assert laws["tau_y"]["ci"]["beta10"][0] < laws["tau_y"]["beta10"] < laws["tau_y"]["ci"]["beta10"][1]
    summary = yaml.safe_load((out / "summary.yaml").read_text())
    for key in ("tau_y_pa", "eta_b_pa_s"):
        assert set(summary[key]) == {"median", "mean", "sd", "p05", "p95"}
        assert summary[key]["p05"] < summary[key]["median"] < summary[key]["p95"]
    assert -1 <= summary["correlation_log"] <= 1 and summary["c_v"]["distribution"] == "truncated_normal"
    doe = yaml.safe_load((out / "doe_levels.yaml").read_text())
    assert doe["tau_B"]["low"] < doe["tau_B"]["centre"] < doe["tau_B"]["high"]
    assert doe["tau_B"]["centre"] == summary["tau_y_pa"]["median"]
    with xr.open_dataset(out / "parameters.nc") as ds:
        assert ds["tau_y"].attrs["units"] == "Pa" and ds["eta_B"].attrs["units"] == "Pa s"
        assert ds["C_v"].size == 2000 and np.all(np.isfinite(ds["tau_y"].values))
    for png in ("flow_curves.png", "apparent_viscosity.png", "yield_stress_vs_cv.png"):
        assert (out / png).stat().st_size > 10_000


def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    text = EXAMPLE.read_text().splitlines()
    text[6] = text[6].rsplit(",", 2)[0] + ",-30," + text[6].rsplit(",", 1)[1]
    bad.write_text("\n".join(text) + "\n")
    out = tmp_path / "out"
    assert main(["rheology", str(_study(tmp_path, bad)), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "column 'speed [rpm]'" in err and "row 3" in err and len(err.strip().splitlines()) == 1
    assert not out.exists() or not any(out.iterdir())


def test_cli_unknown_config_key(tmp_path, capsys):
    shutil.copy(EXAMPLE, tmp_path / "v.csv")
    assert main(["rheology", str(_study(tmp_path, tmp_path / "v.csv", fit_onn="couette")), "-o", str(tmp_path)]) == 2
    assert "rheology.fit_onn" in capsys.readouterr().err


def test_cli_bad_geometry(tmp_path, capsys):
    study = _study(tmp_path, EXAMPLE, geometry={"bob_radius_mm": 12.0, "cup_radius_mm": 11.0})
    assert main(["rheology", str(study), "-o", str(tmp_path / "out")]) == 2
    assert "rheology.geometry.cup_radius_mm" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
