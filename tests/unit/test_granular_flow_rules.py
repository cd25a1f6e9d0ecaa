"""Bagnold-profile fit on synthetic profiles."""

import numpy as np
import pytest

from dfpipe.granular.flow_rules import bagnold, bagnold_fit


def test_bagnold_fit_recovers_synthetic_parameters():
    y = np.linspace(0.02, 0.32, 121)
    u = bagnold(y, 0.3, 15.0, 0.30, y_base=0.02)
    fit = bagnold_fit(y, u, 0.30, y_base=0.02)
    assert fit["u_b"] == pytest.approx(0.3, abs=1e-12)
    assert fit["A"] == pytest.approx(15.0, rel=1e-12)
    rng = np.random.default_rng(0)
    noisy = u + rng.normal(0, 0.01, y.size)
    fit = bagnold_fit(y, noisy, 0.30, y_base=0.02, exclude_base=0.02, exclude_top=0.02)
    assert fit["A"] == pytest.approx(15.0, rel=0.02)
    assert fit["rms"] == pytest.approx(0.01, rel=0.3)
    # a linear profile is not Bagnold: the residual shows it
    lin = bagnold_fit(y, 10 * (y - 0.02), 0.30, y_base=0.02)
    assert lin["rms_rel"] > 0.02
    with pytest.raises(ValueError):
        bagnold_fit(y[:2], u[:2], 0.30)
