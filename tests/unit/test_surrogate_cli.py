"""The surrogate CLI on synthetic reservoir case files (format of docs/interfaces.md)."""

import itertools
import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from dfpipe.cli import main

STUDY = {
    "scenes": ["lab"],
    "capture": {
        "scene": "lab",
        "design": {"type": "full_factorial",
                   "factors": {"tau_B": [3, 60], "eta_B": [0.01, 0.3], "slope_deg": [10], "water_level": [0.11, 0.25]}},
        "models": ["linear", "log"],
        "montecarlo": {"samples": 4096, "distributions": {"tau_B": {"type": "loguniform", "low": 3, "high": 60}}},
    },
}


def q_all(tau, eta, h):
    return 0.05 - 0.0004 * tau - 0.01 * eta + 0.2 * h  # m2; rises with the water level


def write_case(path, tau, eta, theta, h, drop=None):
    q = q_all(tau, eta, h)
    ds = xr.Dataset({"overflow_volume": ((), q), "overflow_volume_debris": ((), 0.3 * q), "inflow_volume": ((), 0.2)},
                    attrs={"tau_B": tau, "eta_B": eta, "slope_deg": theta, "water_level": h})
    if drop:
        ds = ds.drop_vars(drop)
    ds.to_netcdf(path)


@pytest.fixture
def study(tmp_path):
    cfg = tmp_path / "study.yaml"
    cfg.write_text(yaml.safe_dump(STUDY))
    cases = []
    for tau, eta, h in itertools.product([3, 60], [0.01, 0.3], [0.11, 0.25]):
        p = tmp_path / f"tauB{tau:g}_etaB{eta:g}_theta10_h{h:g}.nc"
        write_case(p, tau, eta, 10.0, h)
        cases.append(str(p))
    return tmp_path, str(cfg), cases


def test_design_fit_capture_chain(study):
    tmp, cfg, cases = study
    assert main(["surrogate", "design", "--config", cfg, "-o", str(tmp / "design.csv")]) == 0
    design = pd.read_csv(tmp / "design.csv")
    assert len(design) == 8 and sorted(design["case"]) == sorted(p.split("/")[-1][:-3] for p in cases)

    assert main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json"),
                 "--plots", str(tmp / "plots")]) == 0
    s = json.loads((tmp / "surfaces.json").read_text())
    lin = s["responses"]["overflow_volume"]["models"]["linear"]
    beta = dict(zip(lin["labels"], lin["coefficients"]))
    assert beta == pytest.approx({"1": 0.05, "tau_B": -0.0004, "eta_B": -0.01, "water_level": 0.2})
    assert s["design_box"]["slope_deg"] == [10.0, 10.0] and s["inflow_volume"]["mean"] == pytest.approx(0.2)

    out = tmp / "capture.nc"
    assert main(["surrogate", "capture", str(tmp / "surfaces.json"), "--config", cfg, "-o", str(out),
                 "--plots", str(tmp / "plots"), "--summary", str(tmp / "capture.yaml")]) == 0
    with xr.open_dataset(out) as ds:
        assert ds.sizes["sample"] == 4096 and list(ds["water_level"].values) == [0.11, 0.25]
        c = ds["capture_rate_debris"].values
        assert np.allclose(c, 1 - 0.3 * np.maximum(q_all(ds["tau_B"].values, ds["eta_B"].values,
                                                         ds["water_level"].values[:, None]), 0) / 0.2, atol=1e-6)
        assert ds["capture_rate_debris_mean"].values[0] > ds["capture_rate_debris_mean"].values[1]
    summary = yaml.safe_load((tmp / "capture.yaml").read_text())
    assert summary["finding"]["capture_rate_debris"]["verdict"] == "holds"
    assert summary["meta"]["cases_check"]["higher_at_lower_level"] == 4
    assert {p.name for p in (tmp / "plots").iterdir()} == {
        "surface_overflow_volume.png", "surface_overflow_volume_debris.png", "capture_rate.png",
        "capture_rate_debris.png"}


def test_capture_from_rheology_parameters(study, tmp_path):
    tmp, cfg, cases = study
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    doc = yaml.safe_load(open(cfg))
    doc["capture"]["thresholds"] = [0.55, 0.65, 0.7]  # inside the range of C here
    open(cfg, "w").write(yaml.safe_dump(doc))
    cv = np.linspace(0.2, 0.4, 400)
    xr.Dataset({"C_v": ("sample", cv), "tau_y": ("sample", 3 * np.exp(14 * (cv - 0.2))),
                "eta_B": ("sample", 0.01 * np.exp(17 * (cv - 0.2)))}).to_netcdf(tmp / "parameters.nc")
    assert main(["surrogate", "capture", str(tmp / "surfaces.json"), "--parameters", str(tmp / "parameters.nc"),
                 "--config", cfg, "-o", str(tmp / "capture.nc")]) == 0
    with xr.open_dataset(tmp / "capture.nc") as ds:
        assert ds["tau_B"].min() >= 3 and ds["eta_B"].max() <= 0.3
        assert "parameters.nc" in ds.attrs["source"]
        # 4096 draws resample 400 joint pairs: the intervals are those of 400 samples, not 4096
        assert ds.attrs["effective_samples"] == 400
        p = ds["capture_rate_exceedance"].values
        lo, hi = ds["capture_rate_exceedance_ci_low"].values, ds["capture_rate_exceedance_ci_high"].values
        mid = (p > 0.2) & (p < 0.8)
        assert mid.any() and np.all(hi[mid] - lo[mid] > 2 * 1.9 * np.sqrt(p[mid] * (1 - p[mid]) / 400))


def test_bad_case_file_names_file_and_key_and_writes_nothing(study, capsys):
    tmp, cfg, cases = study
    write_case(cases[0], 3, 0.01, 10.0, 0.11, drop="overflow_volume_debris")
    assert main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and cases[0] in err[0] and "overflow_volume_debris" in err[0]
    assert not (tmp / "surfaces.json").exists()


def test_missing_capture_block_and_extrapolation_are_refused(study, capsys):
    tmp, cfg, cases = study
    bare = tmp / "bare.yaml"
    bare.write_text(yaml.safe_dump({"scenes": ["lab"]}))
    assert main(["surrogate", "design", "--config", str(bare), "-o", str(tmp / "d.csv")]) == 2
    assert "capture" in capsys.readouterr().err
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    wide = yaml.safe_load(open(cfg))
    wide["capture"]["montecarlo"]["water_levels"] = [0.11, 0.4]
    (tmp / "wide.yaml").write_text(yaml.safe_dump(wide))
    assert main(["surrogate", "capture", str(tmp / "surfaces.json"), "--config", str(tmp / "wide.yaml"),
                 "-o", str(tmp / "capture.nc")]) == 2
    err = capsys.readouterr().err
    assert "wide.yaml: capture.montecarlo.water_levels" in err and "outside the design box" in err
    assert not (tmp / "capture.nc").exists()


def test_several_config_files_merge_like_snakemake(study):
    tmp, cfg, cases = study
    override = tmp / "override.yaml"
    override.write_text(yaml.safe_dump({"capture": {"design": {"factors": {"water_level": [0.11]}}}}))
    assert main(["surrogate", "design", "--config", cfg, "--config", str(override), "-o", str(tmp / "d.csv")]) == 0
    design = pd.read_csv(tmp / "d.csv")
    # the override replaces the water-level list and keeps every other key of the first file
    assert len(design) == 4 and set(design["water_level"]) == {0.11} and set(design["tau_B"]) == {3, 60}


@pytest.mark.parametrize("fault, key", [("attr", "water_level"), ("nan", "overflow_volume"),
                                        ("negative", "inflow_volume"), ("duplicate", "tau_B")])
def test_each_bad_case_file_is_named(study, capsys, fault, key):
    tmp, cfg, cases = study
    with xr.open_dataset(cases[1]) as src, xr.open_dataset(cases[0]) as first:
        ds, first_attrs = src.load(), dict(first.attrs)
    if fault == "attr":
        del ds.attrs["water_level"]
    elif fault == "nan":
        ds["overflow_volume"] = ((), np.nan)
    elif fault == "negative":
        ds["inflow_volume"] = ((), -1.0)
    else:
        ds.attrs.update(first_attrs)
    ds.to_netcdf(cases[1])
    assert main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")]) == 2
    err = capsys.readouterr().err
    assert f"{cases[1]}: {key}" in err and not (tmp / "surfaces.json").exists()


def test_poor_surface_skill_is_flagged(study):
    tmp, cfg, cases = study
    for p in cases:  # debris overflow = the three-factor interaction, orthogonal to every fitted term: no skill
        with xr.open_dataset(p) as src:
            ds = src.load()
        sign = np.sign((ds.attrs["tau_B"] - 30) * (ds.attrs["eta_B"] - 0.15) * (ds.attrs["water_level"] - 0.18))
        ds["overflow_volume_debris"] = ((), 0.005 + 0.004 * float(sign))
        ds.to_netcdf(p)
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    assert main(["surrogate", "capture", str(tmp / "surfaces.json"), "--config", cfg, "-o", str(tmp / "c.nc"),
                 "--summary", str(tmp / "c.yaml")]) == 0
    warnings = yaml.safe_load((tmp / "c.yaml").read_text())["meta"]["warnings"]
    assert len(warnings) == 1 and warnings[0].startswith("overflow_volume_debris: the chosen model's leave-one-out Q2")
    with xr.open_dataset(tmp / "c.nc") as ds:
        assert "overflow_volume_debris" in ds.attrs["warnings"]


def test_bad_parameters_file_is_named(study, capsys):
    tmp, cfg, cases = study
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    bad = tmp / "parameters.nc"
    xr.Dataset({"tau_y": ("sample", [10.0, np.nan])}).to_netcdf(bad)
    assert main(["surrogate", "capture", str(tmp / "surfaces.json"), "--parameters", str(bad), "--config", cfg,
                 "-o", str(tmp / "capture.nc")]) == 2
    assert f"{bad}: tau_y" in capsys.readouterr().err and not (tmp / "capture.nc").exists()


def _set_attr(path, name, value):
    with xr.open_dataset(path) as src:
        ds = src.load()
    ds.attrs[name] = value
    ds.to_netcdf(path)


@pytest.mark.parametrize("error, verdict", [(0.01, "holds"), (0.03, "inconclusive")])
def test_discretisation_error_is_stated_and_enters_the_finding_check(study, error, verdict):
    tmp, cfg, cases = study
    for p in cases:
        _set_attr(p, "capture_rate_debris_discretisation_error", error)
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    assert main(["surrogate", "capture", str(tmp / "surfaces.json"), "--config", cfg, "-o", str(tmp / "c.nc"),
                 "--summary", str(tmp / "c.yaml")]) == 0
    doc = yaml.safe_load((tmp / "c.yaml").read_text())
    assert doc["rates"]["capture_rate_debris"]["0.11"]["discretisation_error"] == pytest.approx(error)
    assert doc["rates"]["capture_rate"]["0.11"]["discretisation_error"] == "not estimated"
    (pair,) = doc["finding"]["capture_rate_debris"]["pairs"]
    # C^df(0.11) - C^df(0.25) = 0.3 * 0.2 * 0.14 / 0.2 = 0.042; the bound adds e_low + e_high
    assert pair["mean_difference"] == pytest.approx(0.042, rel=1e-6)
    assert pair["discretisation_error"] == pytest.approx(2 * error)
    assert pair["combined_interval"][0] == pytest.approx(pair["ci"][0] - 2 * error)
    assert pair["verdict_sampling_only"] == "holds" and pair["verdict"] == verdict
    assert pair["exceeds_combined_uncertainty"] is (verdict == "holds")
    assert doc["finding"]["capture_rate_debris"]["verdict"] == verdict
    with xr.open_dataset(tmp / "c.nc") as ds:
        assert ds["capture_rate_debris_discretisation_error"].values == pytest.approx([error, error])
        assert np.isnan(ds["capture_rate_discretisation_error"].values).all()
        assert "exceeds the combined uncertainty" in ds.attrs["finding"]


def test_without_discretisation_error_it_is_not_estimated(study):
    tmp, cfg, cases = study
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    main(["surrogate", "capture", str(tmp / "surfaces.json"), "--config", cfg, "-o", str(tmp / "c.nc"),
          "--summary", str(tmp / "c.yaml")])
    doc = yaml.safe_load((tmp / "c.yaml").read_text())
    assert doc["meta"]["discretisation_error"].startswith("not estimated")
    assert doc["finding"]["capture_rate_debris"]["pairs"][0]["discretisation_error"] == "not estimated"
    assert "no discretisation error (not estimated)" in doc["finding"]["statement"]
    with xr.open_dataset(tmp / "c.nc") as ds:
        assert ds.attrs["discretisation_error"].startswith("not estimated")


def test_negative_discretisation_error_is_named(study, capsys):
    tmp, cfg, cases = study
    _set_attr(cases[2], "capture_rate_discretisation_error", -0.01)
    assert main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")]) == 2
    err = capsys.readouterr().err
    assert f"{cases[2]}: capture_rate_discretisation_error" in err and not (tmp / "surfaces.json").exists()


def test_surfaces_without_covariance_are_named(study, capsys):
    tmp, cfg, cases = study
    for p in cases[:3]:  # noisy debris overflow, so the surface has a covariance to draw from
        with xr.open_dataset(p) as src:
            ds = src.load()
        ds["overflow_volume_debris"] = ((), float(ds["overflow_volume_debris"]) * 1.1)
        ds.to_netcdf(p)
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    doc = json.loads((tmp / "surfaces.json").read_text())
    rec = doc["responses"]["overflow_volume_debris"]
    del rec["models"][rec["chosen"]]["covariance"]  # as an older fit wrote it
    (tmp / "surfaces.json").write_text(json.dumps(doc))
    assert main(["surrogate", "capture", str(tmp / "surfaces.json"), "--config", cfg,
                 "-o", str(tmp / "capture.nc")]) == 2
    err = capsys.readouterr().err
    assert f"{tmp / 'surfaces.json'}: responses.overflow_volume_debris.models." in err and "covariance" in err
    assert not (tmp / "capture.nc").exists()


def test_capture_summary_carries_the_multifidelity_budget(study, tmp_path):
    tmp, cfg, cases = study
    main(["surrogate", "fit", *cases, "--config", cfg, "-o", str(tmp / "surfaces.json")])
    budget = pd.DataFrame([{"output": "capture_rate", "water_level": 0.11, "statistic": "mean", "estimate": 0.7,
                            "surrogate_sd": 0.01, "montecarlo_sd": 0.001, "bias": 0.02, "total_half_width": 0.04}])
    budget.to_csv(tmp / "budget.csv", index=False)
    args = ["surrogate", "capture", str(tmp / "surfaces.json"), "--config", cfg, "-o", str(tmp / "c.nc"),
            "--summary", str(tmp / "c.yaml"), "--multifidelity"]
    assert main([*args, str(tmp / "budget.csv")]) == 0
    rows = yaml.safe_load((tmp / "c.yaml").read_text())["multifidelity_budget"]
    assert rows[0]["total_half_width"] == 0.04 and rows[0]["bias"] == 0.02
    budget.drop(columns="bias").to_csv(tmp / "bad.csv", index=False)
    assert main([*args, str(tmp / "bad.csv")]) == 2
