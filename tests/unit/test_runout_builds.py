"""The serial and parallel builds of the runout's particle loops give the same numbers to
round-off (forced builds, the default thread count; fastmath code may differ in the last bit
between the builds): a parallel loop must not lose the writes into its outputs (runout package
doc). Reference: the serial build, whose results the other unit tests check against brute force
and analytic values."""

import numpy as np
import pytest

from dfpipe import dispatch
from dfpipe.runout import bed, physics, sph

import test_runout_neighbours as nbrs


def _both(run):
    """run() in each build; its returned arrays."""
    out = {}
    for build in ("serial", "parallel"):
        with dispatch.forced(build):
            dispatch.use_parallel(1, 1)
            out[build] = [np.array(a, copy=True) for a in run()]
    return out["serial"], out["parallel"]


@pytest.mark.parametrize("by_number", [False, True])
def test_depth_pass(by_number):
    (x, y, vol, d, ell, *_), cells = nbrs._setup(1)
    n = x.size

    def run():
        dd, ee, resid, omega, psi = d.copy(), ell.copy(), np.zeros(n), np.zeros(n), np.zeros(n)
        rule = sph.SmoothingRule(1.3, by_number, 3.0, 1e-3, 1.0, 20, 1e-13)
        sph.depth_solve(x, y, vol, dd, ee, np.zeros(n), 0.0, n, rule, cells, resid, omega, psi)
        return dd, ee, resid, omega, psi

    serial, parallel = _both(run)
    for a, b in zip(serial[:2], parallel[:2]):  # d, ell
        _same(a, b)
    for a, b in zip(serial[2:], parallel[2:]):  # residual (round-off level here), omega, psi (one is constant)
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12)


def _same(a, b):
    assert np.abs(a).max() > 0  # the loop wrote
    assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(a).max())


def test_force_pass():
    (x, y, vol, d, ell, ux, uy, pc, omega, psi, snd), cells = nbrs._setup(2)
    serial, parallel = _both(lambda: nbrs._forces(x, y, ux, uy, vol, d, ell, pc, omega, psi, snd, 1.0, cells))
    for a, b in zip(serial, parallel):  # pair sums in another order: round-off only
        _same(a, b)


def test_bed_sample_and_kick():
    rng = np.random.default_rng(3)
    ny, nx, n = 12, 15, 300
    yy, xx = np.mgrid[0:ny, 0:nx]
    elevation = 0.3 * xx + 0.05 * (yy - 6.0) ** 2
    fields, _ = bed.bed_fields(elevation, np.ones((ny, nx), bool), 1.0, 1.0, True)
    grid = bed.TerrainGrid(0.0, float(ny - 1), 1.0, 1.0, nx, ny)
    x, y = rng.uniform(0, nx - 1, n), rng.uniform(0, ny - 1, n)
    u = rng.normal(0.0, 2.0, (3, n))
    law = physics.BasalLaw(physics.VOELLMY, 0.2, 500.0, 2000.0, 9.81, 1e-4)

    def run():
        ux, uy, uz = u.copy()
        out = bed.BedSample(*(np.zeros(n) for _ in range(5)), np.zeros(n, np.int64))
        bed.sample(x, y, ux, uy, uz, n, fields, grid, 9.81, out)
        h = np.full(n, 0.3)
        physics.kick(ux, uy, uz, np.ones(n), -np.ones(n), out, h, n, 0.01, law, np.ones(n))
        return (*out, ux, uy, uz)

    for a, b in zip(*_both(run)):
        _same(a, b)
