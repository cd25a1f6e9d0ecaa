"""MPS operators against closed forms on perfect lattices (reservoir stage)."""

import numpy as np
import pytest

from dfpipe.analytic import mps_lattice as ref
from dfpipe.reservoir.kernel import lattice_reference, make_reference, pair_weights
from dfpipe.reservoir.material import effective_viscosity
from dfpipe.reservoir.neighbours import NeighbourList
from dfpipe.reservoir.operators import laplacian, number_density, plain_gradient, shear_rate
from dfpipe.reservoir.walls import Contacts, Walls

L0 = 0.1


def lattice(nx, ny, l0=L0, y0=0.5):
    x, y = np.meshgrid(np.arange(nx) * l0, (np.arange(ny) + y0) * l0)
    return np.c_[x.ravel(), y.ravel()]


@pytest.mark.parametrize("re", [2.1, 3.1, 4.0])
def test_n0_lambda_against_closed_form_and_notes(re):
    n0, lam = lattice_reference(re)
    assert n0 == pytest.approx(ref.n0_closed_form(re), rel=1e-12)
    assert lam == pytest.approx(ref.lambda_closed_form(re), rel=1e-12)
    assert (n0, lam) == pytest.approx(ref.NOTES_N0_LAMBDA[re], abs=1e-6)


def interior(pos, margin):
    lo, hi = pos.min(0) + margin, pos.max(0) - margin
    return np.all((pos > lo) & (pos < hi), axis=1)


def test_gradient_of_linear_field_and_laplacian_of_r2_are_exact():
    r = make_reference(2.1, 2.1, 3.1)
    pos = lattice(15, 15)
    nl = NeighbourList(3.1 * L0)
    nl.build(pos)
    phi = 3.0 * pos[:, 0] - 2.0 * pos[:, 1] + 1.0
    g = np.zeros((len(pos), 2))
    plain_gradient(phi, nl.start, nl.nbr, nl.rx, nl.ry, nl.r, 2.1 * L0, r.n0_g, g)
    lap = np.zeros(len(pos))
    r2 = (pos**2).sum(1)
    laplacian(r2, nl.start, nl.nbr, nl.r, 3.1 * L0, r.lap_coef / L0**2, lap)
    inside = interior(pos, 3.2 * L0)
    assert inside.sum() > 20
    np.testing.assert_allclose(g[inside], np.tile([3.0, -2.0], (inside.sum(), 1)), atol=1e-10)
    np.testing.assert_allclose(lap[inside], 4.0, atol=1e-9)  # 2d for phi = |r|^2


@pytest.mark.parametrize("re", [2.1, 3.1])
def test_wall_weight_table_matches_notes(re):
    r = make_reference(re, re, 3.1)
    for dist, z in ref.NOTES_WALL_WEIGHT[re].items():
        k = dist / r.table_dx
        val = np.interp(k, np.arange(r.table.shape[1]), r.table[0])
        assert val == pytest.approx(z, abs=2e-3)


def wall_density(pos, walls, r, l0=L0):
    c = Contacts()
    c.update(pos, walls, r.re_lap * l0)
    c.sum_up(r, l0)
    nl = NeighbourList(r.re_lap * l0)
    nl.build(pos)
    n = np.zeros(len(pos))
    w = np.empty(nl.start[-1])
    pair_weights(nl.r[:nl.start[-1]], r.re_n * l0, w)
    number_density(nl.start, w, c.sums, n)
    return n


def test_wall_weight_plus_fluid_sum_is_n0_near_flat_wall():
    r = make_reference(2.1, 2.1, 3.1)
    pos = lattice(21, 8)
    walls = Walls.from_polylines([([(-5.0, 0.0), (5.0, 0.0)], 0)])
    n = wall_density(pos, walls, r)
    mid = np.abs(pos[:, 0] - 1.0) < 0.35
    rows = pos[mid, 1] < 3.0 * L0
    np.testing.assert_allclose(n[mid][rows], r.n0_n, rtol=1e-3)


def test_inside_corner_counts_the_corner_once():
    r = make_reference(2.1, 2.1, 3.1)
    x, y = np.meshgrid((np.arange(10) + 0.5) * L0, (np.arange(10) + 0.5) * L0)
    pos = np.c_[x.ravel(), y.ravel()]
    walls = Walls.from_polylines([([(0.0, 5.0), (0.0, 0.0), (5.0, 0.0)], 0)])
    n = wall_density(pos, walls, r)
    corner = (pos[:, 0] < 3 * L0) & (pos[:, 1] < 3 * L0)
    np.testing.assert_allclose(n[corner], r.n0_n, rtol=2e-3)


def test_simple_shear_rate_and_papanastasiou_limits():
    r = make_reference()
    pos = lattice(15, 15)
    nl = NeighbourList(r.re_lap * L0)
    nl.build(pos)
    G = 2.5
    vel = np.c_[G * pos[:, 1], np.zeros(len(pos))]
    ws = np.zeros((len(pos), 12))
    gd = np.zeros(len(pos))
    wg = np.empty(nl.start[-1])
    pair_weights(nl.r[:nl.start[-1]], r.re_g * L0, wg)
    shear_rate(vel, nl.start, nl.nbr, nl.rx, nl.ry, nl.r, wg, r.n0_g, ws, gd)
    inside = interior(pos, 2.2 * L0)
    np.testing.assert_allclose(gd[inside], G, rtol=1e-10)  # gammadot = sqrt(2 D:D) = G
    eta = np.zeros(3)
    effective_viscosity(np.array([G, 0.0, 1e3]), np.array([1, 1, 1]), np.array([1e-3, 0.3]),
                        np.array([0.0, 15.0]), 100.0, eta)
    assert eta[0] == pytest.approx(0.3 + 15.0 * (1 - np.exp(-100 * G)) / G)
    assert eta[1] == pytest.approx(0.3 + 100 * 15.0)  # eta_B + m tau_B at rest
    assert eta[2] == pytest.approx(0.3 + 15.0 / 1e3, rel=1e-9)  # Bingham limit tau/gammadot + eta_B


def test_pressure_rhs_default_path_is_the_plain_source_term():
    """With relaxation everywhere and no incremental compressibility the right-hand side is
    -div/dt + gamma (n - n0)/(n0 dt^2) + c g.sum_w r w, summed in that order (bit for bit), 0 on the
    surface; relaxation off drops only its term; the incremental term adds alpha/dt^2 p_old."""
    from dfpipe.reservoir.linear import pressure_rhs
    from dfpipe.reservoir.walls import WS_HX, WS_HY, WS_SY

    rng = np.random.default_rng(5)
    n, n0, dt, gamma, coef = 200, 6.54, 2.5e-4, 0.01, 1.7e3
    div, nd, p_old = rng.normal(size=n), n0 * (1 + 0.05 * rng.normal(size=n)), rng.uniform(0, 3e3, n)
    ws = rng.normal(size=(n, WS_SY + 1))
    surface = rng.random(n) < 0.2
    g = np.array([0.0, -9.81])
    b = np.empty(n)
    pressure_rhs(div, nd, n0, dt, 1.0, gamma, surface, np.ones(n, bool), 0.0, p_old, g, ws, coef, b)
    expected = (-1.0 * div / dt + gamma * (nd - n0) / (n0 * dt * dt)) + coef * (g[0] * ws[:, WS_HX] + g[1] * ws[:, WS_HY])
    expected[surface] = 0.0
    assert np.array_equal(b, expected)
    relaxed = rng.random(n) < 0.5
    alpha = 4.5e-10 / dt**2
    pressure_rhs(div, nd, n0, dt, 1.0, gamma, surface, relaxed, alpha, p_old, g, ws, coef, b)
    terms = (-1.0 * div / dt + np.where(relaxed, gamma * (nd - n0) / (n0 * dt * dt), 0.0)
             + coef * (g[0] * ws[:, WS_HX] + g[1] * ws[:, WS_HY]) + alpha * p_old)
    terms[surface] = 0.0
    np.testing.assert_allclose(b, terms, rtol=1e-12, atol=1e-9)
