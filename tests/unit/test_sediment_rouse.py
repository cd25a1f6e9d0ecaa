"""Rouse fit on synthetic profiles with known Z (exact, and with 10 % log-normal noise)."""

import math

import numpy as np
import pytest

from dfpipe.errors import InputError
from dfpipe.sediment.rouse import fit_rouse, rouse_profile, transport_class


@pytest.mark.parametrize("z", [0.5, 0.82, 2.27, 6.53])
@pytest.mark.parametrize("mode", ["free", "fixed"])
def test_exact_profile_recovers_z(z, mode):
    h = 0.1
    y = np.linspace(0.0025, 0.0975, 39)
    c = rouse_profile(y, h, 0.02, z, c_a=0.3)
    fit = fit_rouse(y, c, h, mode=mode)
    assert fit["Z"] == pytest.approx(z, rel=1e-3 if mode == "fixed" else 1e-10)
    assert fit["c_a"] == pytest.approx(0.3, rel=5e-2 if mode == "fixed" else 1e-10)
    assert fit["r2"] > 0.999


def test_noisy_profile_within_its_standard_error():
    rng = np.random.default_rng(3)
    h, z = 0.1, 2.0
    y = np.linspace(0.0025, 0.0975, 39)
    hits = 0
    for _ in range(200):
        c = rouse_profile(y, h, 0.02, z, 0.2) * np.exp(0.1 * rng.standard_normal(y.size))
        f = fit_rouse(y, c, h)
        hits += abs(f["Z"] - z) < 1.96 * f["Z_se"]
    assert 0.88 < hits / 200 < 0.99  # ~95 % coverage; measured 0.945


def test_classes_and_bad_input():
    assert transport_class(10.21) == "bed load"
    assert transport_class(2.27) == "suspended load (50 %)"
    assert transport_class(0.82) == "suspended load (100 %)"
    assert transport_class(0.5) == "wash load"
    assert transport_class(math.nan) == "undetermined"
    y = np.linspace(0.01, 0.09, 9)
    assert fit_rouse(y, np.zeros(9), 0.1)["class"] == "undetermined"  # nothing suspended (g_f = 0)
    with pytest.raises(InputError):
        fit_rouse(y, np.ones(9), 0.1, a=0.2)
