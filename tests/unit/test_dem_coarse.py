"""Coarse-graining of the DEM engine: mass and contact stress integrate to the particle sums."""

import math

import numpy as np
import pytest

from dfpipe.dem import coarse


class _Sim:
    """The attributes ``coarse.sample`` reads."""

    def __init__(self, x, v, w, mass, rec):
        self.x, self.v, self.w, self.mass, self.n = x, v, w, mass, len(mass)
        self._rec = rec

    def contacts(self):
        return self._rec


def test_integrals_match_particle_sums():
    rng = np.random.default_rng(3)
    n = 50
    x = np.column_stack([rng.uniform(0, 1, n), rng.uniform(0.3, 0.7, n), rng.uniform(0, 1, n)])
    v = rng.normal(0, 1, (n, 3))
    v[:, 0] += 2.0
    mass = rng.uniform(1, 2, n)
    rec = np.zeros((10, 8))
    for c in range(10):
        i, j = rng.choice(n, 2, replace=False)
        b = x[i] - x[j]
        rec[c] = [i, j, *rng.normal(0, 1, 3), *b]
    area = 0.5
    grid = np.linspace(0.0, 1.0, 2001)
    fields = coarse.new_fields(grid.size)
    one = coarse.sample(fields, _Sim(x, v, v * 0.1, mass, rec), grid, 0.02, area)
    dy = grid[1] - grid[0]
    assert np.trapezoid(fields["rho"], dx=dy) == pytest.approx(mass.sum() / area, rel=1e-4)
    assert np.trapezoid(fields["mom"][:, 0], dx=dy) == pytest.approx((mass * v[:, 0]).sum() / area, rel=1e-4)
    expect = np.einsum("ca,cb->ab", rec[:, 2:5], rec[:, 5:8]) / area
    got = np.trapezoid(fields["sig_con"], dx=dy, axis=0)
    assert np.allclose(got, expect, rtol=0, atol=2e-4 * np.abs(expect).max())  # the 4 w cut-off drops 6e-5
    # a uniform velocity has no kinetic stress; the profile u recovers it
    fields = coarse.new_fields(grid.size)
    v2 = np.tile([1.5, 0.0, -0.5], (n, 1))
    one = coarse.sample(fields, _Sim(x, v2, v2, mass, rec[:0]), grid, 0.02, area)
    inside = one["rho"] > 1e-3 * one["rho"].max()
    assert np.allclose(one["u"][inside], [1.5, 0.0, -0.5])
    assert np.abs(fields["sig_kin"]).max() < 1e-9 * fields["rho"].max()
    assert math.isfinite(float(fields["sig_kin"].sum()))
