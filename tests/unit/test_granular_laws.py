"""Fitted granular friction laws (dfpipe.granular.laws): mu(I) and Pouliquen's flow rule with
h_stop(theta) recovered from synthetic data with known parameters (within their intervals, and
intervals that cover at about their confidence), and the parameter file round trip and checks."""

import math

import numpy as np
import pytest
import yaml

from dfpipe.errors import InputError
from dfpipe.granular import laws

# Jop, Forterre & Pouliquen (2006) glass beads: mu_s = tan 20.9 deg, mu_2 = tan 32.76 deg, I_0 = 0.279
MU_S, MU_2, I_0 = math.tan(math.radians(20.9)), math.tan(math.radians(32.76)), 0.279
# a flow rule of the order of Pouliquen (1999) / Forterre & Pouliquen (2003) glass beads
MU1, MU2, L, BETA, D = math.tan(math.radians(21.0)), math.tan(math.radians(30.7)), 1.3, 0.14, 5e-4


def synthetic_mu_i(rng, n=40, noise=0.005):
    i = 10 ** rng.uniform(-3, 0, n)
    return i, laws.mu_of_i(i, MU_S, MU_2, I_0) + rng.normal(0, noise, n)


def test_mu_of_i_recovered_within_intervals():
    rng = np.random.default_rng(11)
    fit = laws.fit_mu_of_i(*synthetic_mu_i(rng))
    ci = fit.intervals(0.95)
    for k, true in (("mu_s", MU_S), ("mu_2", MU_2), ("I_0", I_0)):
        assert ci[k][0] < true < ci[k][1], (k, ci[k], true)
    assert fit.params["mu_s"] == pytest.approx(MU_S, abs=0.01)
    assert fit.params["I_0"] == pytest.approx(I_0, rel=0.25)
    exact = laws.fit_mu_of_i(np.logspace(-3, 0, 20), laws.mu_of_i(np.logspace(-3, 0, 20), MU_S, MU_2, I_0) + 1e-12 *
                             np.sin(np.arange(20)))
    assert exact.values == pytest.approx([MU_S, MU_2, I_0], rel=1e-8)


def test_mu_of_i_intervals_cover_at_their_confidence():
    rng = np.random.default_rng(5)
    hits, reps = np.zeros(3), 150
    for _ in range(reps):
        fit = laws.fit_mu_of_i(*synthetic_mu_i(rng, n=30, noise=0.01))
        ci = fit.intervals(0.9)
        hits += [ci[k][0] < t < ci[k][1] for k, t in (("mu_s", MU_S), ("mu_2", MU_2), ("I_0", I_0))]
    cover = hits / reps
    assert np.all((cover > 0.8) & (cover < 0.98)), cover  # 0.9 nominal (linearised intervals)


def synthetic_flow(rng, noise_fr=0.01, noise_tan=0.003, gamma=0.0):
    theta_s = rng.uniform(22.0, 29.0, 25)
    hs = laws.h_stop(theta_s, MU1, MU2, L * D)
    ts_obs = np.degrees(np.arctan(np.tan(np.radians(theta_s)) + rng.normal(0, noise_tan, hs.size)))
    theta = rng.uniform(22.5, 29.0, 40)
    hsf = laws.h_stop(theta, MU1, MU2, L * D)
    h = hsf * rng.uniform(1.5, 8.0, theta.size)
    fr = BETA * h / hsf - gamma + rng.normal(0, noise_fr, theta.size)
    u = fr * np.sqrt(9.81 * h * np.cos(np.radians(theta)))
    return theta, h, u, ts_obs, hs


def test_flow_rule_recovered_within_intervals():
    rng = np.random.default_rng(2)
    fit = laws.fit_flow_rule(*synthetic_flow(rng), d=D)
    ci = fit.intervals(0.95)
    for k, true in (("mu1", MU1), ("mu2", MU2), ("L", L), ("beta", BETA)):
        assert ci[k][0] < true < ci[k][1], (k, ci[k], true)
    assert fit.params["froude_offset"] == 0.0
    assert fit.params["beta"] == pytest.approx(BETA, rel=0.1)


def test_flow_rule_with_offset_recovered():
    rng = np.random.default_rng(8)
    fit = laws.fit_flow_rule(*synthetic_flow(rng, gamma=0.3), d=D, fit_offset=True)
    ci = fit.intervals(0.95)
    for k, true in (("mu1", MU1), ("mu2", MU2), ("L", L), ("beta", BETA), ("froude_offset", 0.3)):
        assert ci[k][0] < true < ci[k][1], (k, ci[k], true)


def test_h_stop_and_flow_rule_speed_are_consistent():
    th = np.array([22.0, 25.0, 28.0])
    hs = laws.h_stop(th, MU1, MU2, L * D)
    assert np.allclose(laws.tan_theta_of_h_stop(hs, MU1, MU2, L * D), np.tan(np.radians(th)), rtol=1e-14)
    assert laws.h_stop(20.0, MU1, MU2, 1.0) == np.inf and laws.h_stop(31.0, MU1, MU2, 1.0) == 0.0
    u = laws.flow_rule_speed(th, 3 * hs, MU1, MU2, L * D, BETA)
    assert np.allclose(laws.froude(th, 3 * hs, u), 3 * BETA, rtol=1e-14)


def test_parameter_file_round_trip(tmp_path):
    rng = np.random.default_rng(2)
    flow = laws.fit_flow_rule(*synthetic_flow(rng), d=D)
    mu_i = laws.fit_mu_of_i(*synthetic_mu_i(rng))
    doc = laws.parameter_document(flow, D, mu3=math.tan(math.radians(22.2)), mu_i=mu_i, data=["synthetic"])
    path = tmp_path / "friction.yaml"
    laws.write_parameter_file(path, doc)
    back = laws.read_parameter_file(path)
    assert back["mu1"] == pytest.approx(flow.params["mu1"], rel=1e-15)
    assert back["length"] == pytest.approx(flow.params["L"] * D, rel=1e-15)
    assert back["mu3"] == pytest.approx(math.tan(math.radians(22.2)))
    raw = yaml.safe_load(path.read_text())
    assert raw["pouliquen_forterre"]["beta"]["units"] == "-" and raw["pouliquen_forterre"]["d"]["units"] == "m"
    assert len(raw["pouliquen_forterre"]["beta"]["interval"]) == 2 and "stderr" in raw["mu_of_i"]["I_0"]
    assert raw["provenance"]["data"] == ["synthetic"] and raw["provenance"]["n_points"] == 65


@pytest.mark.parametrize("edit, key", [(("format",), "format"), (("version",), "version"),
                                       (("pouliquen_forterre", "mu2"), "pouliquen_forterre.mu2.value"),
                                       (("pouliquen_forterre", "beta"), "pouliquen_forterre.beta.value"),
                                       (("pouliquen_forterre", "length"), "pouliquen_forterre.length.value")])
def test_bad_parameter_file_is_an_input_error(tmp_path, edit, key):
    doc = laws.parameter_document({"mu1": MU1, "mu2": MU2, "L": L, "beta": BETA}, D)
    if edit == ("format",):
        doc["format"] = "other"
    elif edit == ("version",):
        doc["version"] = 7
    else:
        doc[edit[0]][edit[1]]["value"] = {"mu2": 0.1, "beta": -1.0, "length": 1.0}[edit[1]]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(InputError) as exc:
        laws.read_parameter_file(path)
    assert exc.value.key == key


def test_bad_fit_input_is_an_input_error():
    with pytest.raises(InputError):
        laws.fit_mu_of_i([0.1, float("nan"), 0.2, 0.3], [0.4, 0.5, 0.5, 0.6])
    with pytest.raises(InputError):
        laws.fit_mu_of_i([0.1, 0.2, 0.3], [0.4, 0.5])
    with pytest.raises(InputError):
        laws.fit_mu_of_i([0.1, 0.2, 0.3], [0.4, 0.5, 0.55])  # no degree of freedom left


def test_the_runout_reads_the_file_the_stage_writes(tmp_path):
    """The two readers (granular stage, runout) of one file agree; the runout takes L d as its length."""
    from dfpipe.runout import params

    rng = np.random.default_rng(2)
    flow = laws.fit_flow_rule(*synthetic_flow(rng, gamma=0.2), d=D, fit_offset=True)
    path = tmp_path / "friction.yaml"
    laws.write_parameter_file(path, laws.parameter_document(flow, D, mu3=MU1 + 0.02))
    mine = laws.read_parameter_file(path)
    theirs = params.granular_parameter_file(str(path))
    assert theirs == {k: mine[k] for k in theirs}
    assert theirs["length"] == pytest.approx(flow.params["L"] * D, rel=1e-15)
    p = params.from_scene({"runout": {"friction": {"model": "pouliquen_forterre", "granular_from": str(path)}}})
    assert (p.p0, p.p1) == (mine["mu1"], mine["mu2"])
    assert p.extra == tuple(mine[k] for k in ("mu3", "beta", "length", "froude_offset", "exponent"))
