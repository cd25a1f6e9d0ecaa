"""The granular stage: block -> chute spec (bad input names the key), the fit of chute runs to the
friction-law file the runout reads, the report section, and one tiny DEM run through the CLI."""

import math

import numpy as np
import pytest
import xarray as xr
import yaml

from dfpipe.cli import main
from dfpipe.errors import InputError
from dfpipe.granular import laws, stage
from dfpipe.scene import validate

MU_S, MU_2, I_0 = 0.45, 0.70, 0.3
D, RHO_P = 0.02, 2650.0


def block(**kw):
    return validate({"scenes": ["a"], "granular": kw}, "config.schema.yaml", "test")["granular"]


def synthetic_run(slope, flowing=True, h=0.28, seed=0):
    """A chute.nc as run_chute writes it, from mu(I): uniform I at mu = tan(theta), Bagnold profile."""
    rng = np.random.default_rng(seed)
    y = np.arange(0.0, 0.36, 0.0025)
    y0 = 0.02
    t = math.tan(math.radians(slope))
    inertial = I_0 * (t - MU_S) / (MU_2 - t)
    depth = np.clip(y - y0, 0, h)
    p = 0.58 * RHO_P * 9.81 * math.cos(math.radians(slope)) * (h - depth)
    gd = inertial * np.sqrt(np.maximum(p, 1e-9) / RHO_P) / D
    u = np.concatenate([[0.0], np.cumsum(0.5 * (gd[1:] + gd[:-1]) * np.diff(y))]) if flowing else np.zeros_like(y)
    phi = np.where((y > y0) & (y < y0 + h), 0.58, 0.0)
    nan = np.full(y.size, np.nan)
    ds = xr.Dataset({
        "u": ("y", u), "solid_fraction": ("y", phi), "spin": ("y", -0.5 * gd), "granular_temperature": ("y", 0 * y),
        "sigma_xy": ("y", -p * t), "sigma_yy": ("y", p),
        "inertial_number": ("y", np.where(p > 0, inertial * (1 + 0.01 * rng.normal(size=y.size)), nan)),
        "mu_eff": ("y", np.where(p > 0, t + 0.002 * rng.normal(size=y.size), nan)),
        "u_model": ("y", u * 1.02), "spin_model": ("y", -0.5 * gd), "u_model_low": ("y", u), "u_model_high": ("y", u * 1.05),
        "energy_ratio_quantile": ("probability", np.linspace(1, 20, 99)),
    }, coords={"y": y, "probability": np.linspace(0.01, 0.99, 99)})
    um = float(np.average(u[phi > 0], weights=phi[phi > 0])) if flowing else 0.0
    ds.attrs.update(base="rough", slope_deg=float(slope), flowing=int(flowing), steady=int(flowing), kinetic_drift=0.01,
                    base_top_m=y0, particle_diameter_m=D, static_layer_thickness_m=h, t96=14.0, wall_time_s=1.0,
                    u_mean_window=um)
    if flowing:
        ds.attrs.update(flow_depth_m=h, u_surface=float(u[y <= y0 + h][-1]), u_depth_mean=um,
                        froude=float(laws.froude(slope, h, um)), t_model=14.0, model_u_surface=float(u[-1] * 1.02),
                        u_rms_error_rel=0.02, u_max_error_rel=0.03, spin_rms_error_rel=0.05)
    return ds


def test_fit_recovers_mu_of_i_and_writes_a_file_the_runout_reads(tmp_path):
    runs = [synthetic_run(s, flowing=s > 24.5, seed=i) for i, s in enumerate((24, 25, 27, 29, 31))]
    doc = stage.fit(runs, block(slopes_deg=[24, 25, 27, 29, 31]), [f"r{i}.nc" for i in range(5)])
    mi = {k: doc["mu_of_i"][k]["value"] for k in ("mu_s", "mu_2", "I_0")}
    assert mi["mu_s"] == pytest.approx(MU_S, abs=0.01) and mi["mu_2"] == pytest.approx(MU_2, abs=0.03)
    assert "h_stop(24.5 deg)" in doc["provenance"]["note"]  # the stopping bracket split beta and L
    path = tmp_path / "friction_law.yaml"
    laws.write_parameter_file(path, doc)
    from dfpipe.runout.params import granular_parameter_file

    pf = granular_parameter_file(str(path))
    assert pf["mu1"] == pytest.approx(mi["mu_s"]) and pf["beta"] > 0 and pf["length"] > 0
    # steady uniform flow on the fitted rule reproduces a run's Froude number at the fitted mu1, mu2
    run = runs[3]
    fr = laws.flow_rule_speed(29.0, run.attrs["flow_depth_m"], pf["mu1"], pf["mu2"], pf["length"], pf["beta"])
    assert fr / math.sqrt(9.81 * run.attrs["flow_depth_m"] * math.cos(math.radians(29))) == pytest.approx(
        run.attrs["froude"], rel=0.1)
    assert [r["flowing"] for r in doc["runs"]] == [False, True, True, True, True]


def test_fit_without_flowing_runs_names_the_key():
    with pytest.raises(InputError, match="granular.slopes_deg: no run flowed"):
        stage.fit([synthetic_run(20, flowing=False)], block(), ["a.nc"])


@pytest.mark.parametrize("kw, key", [
    ({"restitution": 0}, "granular.restitution"), ({"restitution": 1.5}, "granular.restitution"),
    ({"friction": 0}, "granular.friction"), ({"bases": []}, "granular.bases"),
    ({"slopes_deg": [89]}, "granular.slopes_deg.0"), ({"slopes_deg": [0]}, "granular.slopes_deg.0"),
])
def test_bad_block_is_one_error_naming_the_key(kw, key):
    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        block(**kw)


def test_bad_combinations_name_the_key():
    with pytest.raises(InputError, match="granular.average_time_s"):
        stage.spec_of(block(flow_time_s=1.0, average_time_s=2.0), "rough", 27)
    with pytest.raises(InputError, match="granular.domain.length_m"):
        stage.spec_of(block(domain={"length_m": 0.03}), "rough", 27)
    with pytest.raises(InputError, match="granular.layer_thickness_m"):
        stage.spec_of(block(layer_thickness_m=0.02), "rough", 27)
    spec = stage.spec_of(block(restitution=1.0), "smooth", 27.5)  # e = 1 is allowed (undamped)
    assert spec.restitution == 1.0 and spec.theta_deg == 27.5


def test_report_section_shows_runs_profiles_and_laws(tmp_path):
    from dfpipe.report.sections import granular
    from dfpipe.report.study import Study

    runs = [synthetic_run(s, flowing=s > 24.5, seed=i) for i, s in enumerate((24, 27, 29, 31))]
    cfg = {"study": "t", "scenes": [], "granular": {"slopes_deg": [24, 27, 29, 31], "bases": ["rough"]}}
    study = Study([], cfg, tmp_path / "results")
    study.granular_dir.mkdir(parents=True)
    for ds in runs:
        ds.to_netcdf(study.granular_chute("rough", ds.attrs["slope_deg"]))
    laws.write_parameter_file(study.granular_law, stage.fit(runs, block(slopes_deg=[24, 27, 29, 31]), ["x"]))
    sec = granular.build(study)
    assert sec.absent is None
    assert len(sec.figures) == 6  # profiles and T for each of the three flowing runs
    assert any(r[2] == "STOPPED" for r in sec.tables[0].rows)
    assert any(r[1] == "mu_s" for r in sec.tables[1].rows)


@pytest.mark.slow
def test_cli_tiny_chute_run_then_fit_refusal(tmp_path, monkeypatch):
    """A 49-particle chute (0.07 m cell, 3 layers) through `dfpipe granular run`: it stops at 20 deg
    (file written, flowing = 0, exit 0) and flows at 40 deg; the fit of them refuses one flowing slope."""
    cfg = tmp_path / "study.yaml"
    cfg.write_text(yaml.safe_dump({"scenes": ["a"], "granular": {
        "layer_thickness_m": 0.06, "domain": {"length_m": 0.07, "width_m": 0.07}, "settle_time_s": 0.2,
        "flow_time_s": 0.3, "average_time_s": 0.1, "sample_interval_s": 0.02}}))
    for slope in (20, 40):
        assert main(["granular", "run", str(cfg), "--base", "rough", "--slope", str(slope), "-o",
                     str(tmp_path / f"c{slope}.nc"), "-q"]) == 0
    stopped = xr.open_dataset(tmp_path / "c20.nc")
    flowing = xr.open_dataset(tmp_path / "c40.nc")
    assert stopped.attrs["flowing"] == 0 and np.all(np.isnan(stopped["u_model"]))
    assert flowing.attrs["flowing"] == 1 and np.isfinite(flowing.attrs["t96"])
    assert flowing["u"].attrs["units"] == "m s-1" and flowing.attrs["Conventions"] == "CF-1.8"
    assert np.isfinite(flowing["u_model"]).any()
    assert main(["granular", "fit", str(cfg), str(tmp_path / "c20.nc"), str(tmp_path / "c40.nc"), "-o",
                 str(tmp_path / "law.yaml")]) == 2
    assert not (tmp_path / "law.yaml").exists()
    # two flowing slopes of a 3-layer cell: nothing left 2 diameters from base and top -> the key is named
    with pytest.raises(InputError, match="granular.fit.exclude_diameters"):
        stage.fit([flowing, flowing.assign_attrs(slope_deg=45.0)], block(), ["a", "b"])
