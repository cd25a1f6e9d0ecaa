"""Joint (tau_y, eta_B) samples: moments and correlation implied by laws sharing C_v."""

import numpy as np
import pytest

from dfpipe.analytic.rheology import shared_cv_log_correlation, truncated_normal_moments
from dfpipe.rheology.laws import fit_law
from dfpipe.rheology.sampling import cv_distribution, joint_samples, sample_cv

CV = np.array([0.389, 0.389, 0.41, 0.41, 0.41, 0.433, 0.433, 0.395])


def _laws(scatter):
    rng = np.random.default_rng(5)
    e = scatter * rng.standard_normal((2, CV.size))
    tau = fit_law(CV, 10 ** (-6.7 + 20.0 * CV + e[0]), "tau_y", "Pa")
    eta = fit_law(CV, 10 ** (-4.8 + 11.0 * CV + e[1]), "eta_B", "Pa s")
    return tau, eta


@pytest.mark.parametrize("rho", [0.0, -0.5, 0.6])
def test_correlation_follows_from_shared_cv(rho):
    tau, eta = _laws(0.12)
    dist = cv_distribution({"distribution": "truncated_normal", "mean": 0.405, "sd": 0.012}, tau)
    rng = np.random.default_rng(1)
    cv = sample_cv(dist, 200_000, rng)
    t, e = joint_samples(tau, eta, rho, cv, rng, parameter_uncertainty=False)
    assert cv.min() >= tau.cv_min and cv.max() <= tau.cv_max  # truncated to the fitted range
    mean, var = truncated_normal_moments(0.405, 0.012, tau.cv_min, tau.cv_max)
    assert cv.mean() == pytest.approx(mean, abs=2e-4) and cv.var() == pytest.approx(var, rel=0.02)
    expected = shared_cv_log_correlation(tau.beta10, tau.s_log10, eta.beta10, eta.s_log10, rho, var)
    assert np.corrcoef(np.log(t), np.log(e))[0, 1] == pytest.approx(expected, abs=0.006)
    # marginal of log10 tau_y: mean a + b E[C_v], variance b^2 Var C_v + s^2
    lt = np.log10(t)
    assert lt.mean() == pytest.approx(tau.log10_alpha + tau.beta10 * mean, abs=2e-3)
    assert lt.var() == pytest.approx(tau.beta10**2 * var + tau.s_log10**2, rel=0.02)


def test_no_scatter_gives_the_law_exactly():
    tau, eta = _laws(0.0)
    dist = cv_distribution({"distribution": "uniform"}, tau)
    rng = np.random.default_rng(2)
    cv = sample_cv(dist, 1000, rng)
    t, e = joint_samples(tau, eta, 0.0, cv, rng, parameter_uncertainty=True)
    assert t == pytest.approx(10 ** (-6.7 + 20.0 * cv), rel=1e-9)
    assert np.corrcoef(np.log(t), np.log(e))[0, 1] == pytest.approx(1.0, abs=1e-12)


def test_parameter_uncertainty_predictive_variance():
    """With coefficient draws: Var log10 tau = b^2 Var C_v + s^2 (1 + E[x' (X'X)^-1 x]), x = (1, C_v)."""
    tau, eta = _laws(0.12)
    dist = cv_distribution({"distribution": "truncated_normal"}, tau)
    rng = np.random.default_rng(3)
    t, _ = joint_samples(tau, eta, 0.0, sample_cv(dist, 400_000, rng), rng, parameter_uncertainty=True)
    m, v = truncated_normal_moments(dist.mean, dist.sd, dist.lower, dist.upper)
    leverage = np.trace(tau.xtx_inv @ np.array([[1.0, m], [m, m * m + v]]))
    expected = tau.beta10**2 * v + tau.s_log10**2 * (1.0 + leverage)
    assert np.log10(t).var() == pytest.approx(expected, rel=0.01)


def test_bad_distributions_are_input_errors():
    from dfpipe.errors import InputError

    tau, _ = _laws(0.1)
    with pytest.raises(InputError, match="rheology.c_v.mean"):
        cv_distribution({"distribution": "truncated_normal", "mean": 0.8, "sd": 0.001}, tau, "study.yaml")
    with pytest.raises(InputError, match="rheology.c_v.lower"):
        cv_distribution({"lower": 0.42, "upper": 0.40}, tau, "study.yaml")
