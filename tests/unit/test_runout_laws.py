"""The basal-law table (dfpipe.runout.laws) against the schema, the scene reader, the kernels'
resistance formulas (written out here from the laws' definitions) and docs/runout.md."""

import math
from pathlib import Path

import numpy as np
import pytest

from dfpipe.runout import laws, params, physics
from dfpipe.scene import validate

DOC = Path(__file__).resolve().parents[2] / "docs" / "runout.md"
RHO, G = 2000.0, 9.81


def _friction_schema():
    from dfpipe.scene import _registry_and_schemas

    return _registry_and_schemas()[1]["runout.schema.yaml"]["properties"]["friction"]["properties"]


def test_schema_models_are_the_table_laws():
    props = _friction_schema()
    assert set(props["model"]["enum"]) == {law.model for law in laws.LAWS}
    assert set(props["bingham_law"]["enum"]) == {law.bingham_law for law in laws.LAWS if law.model == "bingham"}
    assert len({law.code for law in laws.LAWS}) == len(laws.LAWS)
    codes = (physics.MANNING_COULOMB, physics.VOELLMY, physics.BINGHAM, physics.BINGHAM_EXACT,
             physics.POULIQUEN_FORTERRE)
    assert codes == tuple(laws.BY_NAME[k].code for k in ("manning_coulomb", "voellmy", "bingham", "bingham_exact",
                                                          "pouliquen_forterre"))


@pytest.mark.parametrize("law", laws.LAWS, ids=lambda law: law.name)
def test_every_law_key_is_in_the_schema_with_its_units(law):
    props = _friction_schema()
    for key, units in law.keys:
        assert key in props, key
        assert f"({units})" in " ".join(props[key]["description"].split()), (key, units)


@pytest.mark.parametrize("law", laws.LAWS, ids=lambda law: law.name)
def test_scene_selects_the_law_and_converts_its_parameters(law):
    fr = {"model": law.model, "friction_angle_deg": 20.0, "pore_pressure_ratio": 0.25, "manning_n": 0.05,
          "voellmy_mu": 0.2, "voellmy_xi": 400.0, "tau_y_pa": 300.0, "eta_b_pa_s": 20.0}
    if law.bingham_law:
        fr["bingham_law"] = law.bingham_law
    p = params.from_scene({"runout": {"friction": fr}})
    expected = {"manning_coulomb": (0.75 * math.tan(math.radians(20.0)), 0.05), "voellmy": (0.75 * 0.2, 400.0),
                "bingham": (300.0, 20.0), "bingham_exact": (300.0, 20.0),
                "pouliquen_forterre": (0.3839, 0.5938)}[law.name]  # the schema defaults of pf_mu1, pf_mu2
    assert p.model == law.code and p.law is law
    assert (p.p0, p.p1) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("name, p0, p1, stress", [
    # rho h (A + B s + C s^2) with the laws' A, B, C (docs/runout.md)
    ("manning_coulomb", 0.3, 0.04, lambda gn, h, s: RHO * h * (gn * 0.3 + gn * 0.04 ** 2 / h ** (4 / 3) * s * s)),
    ("voellmy", 0.2, 500.0, lambda gn, h, s: RHO * h * (gn * 0.2 + G / (500.0 * h) * s * s)),
    ("bingham", 400.0, 30.0, lambda gn, h, s: 1.5 * 400.0 + 3.0 * 30.0 * s / h),
])
def test_kernel_stress_is_the_table_law(name, p0, p1, stress):
    law = physics.BasalLaw(laws.BY_NAME[name].code, p0, p1, RHO, G, 1e-4)
    for gn, h, s in ((9.0, 0.5, 2.0), (8.0, 0.05, 7.0), (9.81, 2.0, 0.1)):
        assert physics.basal_stress(law, gn, h, s) == pytest.approx(stress(gn, h, s), rel=1e-12)


def test_pouliquen_forterre_stress_is_the_table_law():
    """rho h g_n mu(h, Fr): the dynamic branch mu1 + (mu2 - mu1) / (beta h / (L (Fr + Gamma)) + 1) at
    Fr >= beta, the blend (Fr/beta)^gamma (mu(h, beta) - mu_start) + mu_start below, mu_start at rest."""
    mu1, mu2, mu3, beta, ell, gam, ex = 0.36, 0.62, 0.40, 0.14, 0.3, 0.2, 1e-3
    law = physics.BasalLaw(laws.POULIQUEN_FORTERRE, mu1, mu2, RHO, G, 1e-4,
                           mu3, beta, ell, gam, ex)
    mu_start = lambda h: mu3 + (mu2 - mu1) / (h / ell + 1)  # noqa: E731
    mu_dyn = lambda h, fr: mu1 + (mu2 - mu1) / (beta * h / (ell * (fr + gam)) + 1)  # noqa: E731
    for gn, h, s in ((9.0, 0.5, 2.0), (8.0, 0.05, 0.7), (9.81, 2.0, 0.1), (9.0, 1.0, 1e-6), (9.0, 1.0, 0.0)):
        fr = s / math.sqrt(gn * h)
        mu = mu_dyn(h, fr) if fr >= beta else (fr / beta) ** ex * (mu_dyn(h, beta) - mu_start(h)) + mu_start(h)
        assert physics.basal_stress(law, gn, h, s) == pytest.approx(RHO * h * gn * mu, rel=1e-12)


def test_exact_bingham_stress_solves_the_plug_flow_cubic():
    law = physics.BasalLaw(laws.BINGHAM_EXACT, 400.0, 30.0, RHO, G, 1e-4)
    h, s = 0.5, 1.5
    t = physics.basal_stress(law, 9.0, h, s)
    cubic = 2 * t ** 3 - 3 * (400.0 + 2 * 30.0 * s / h) * t ** 2 + 400.0 ** 3
    assert t > 400.0 and abs(cubic) < 1e-9 * t ** 3


def test_doc_law_table_is_current():
    """Regenerate with: python -m dfpipe.runout.laws"""
    text = DOC.read_text()
    assert laws.BEGIN in text and laws.END in text
    assert laws.render(text) == text


def test_default_law_is_the_schema_default():
    fr = validate({}, "runout.schema.yaml", "t")["friction"]
    assert params.Params().model == laws.law_of(fr).code
    tan_delta = (1 - fr["pore_pressure_ratio"]) * math.tan(math.radians(fr["friction_angle_deg"]))
    assert np.isclose(params.Params().p0, tan_delta)
