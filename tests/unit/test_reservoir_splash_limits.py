"""The splash limits of the reservoir MPS: the sparse-neighbour free-surface test and the cap ratio
of the pressure correction (docs/reservoir.md, Splash)."""

import numpy as np
import pytest

from dfpipe.reservoir import solver
from dfpipe.reservoir.solver import MPS, Materials, Settings
from dfpipe.reservoir.walls import Walls

L0 = 0.02
WATER = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, 1e-3]), np.zeros(2))


def _model(pos, vel, **settings):
    walls = Walls.from_polylines([([(0.0, 1.0), (0.0, 0.0), (2.0, 0.0), (2.0, 1.0)], 0)])
    return MPS(Settings(l0=L0, dt_max=2e-4, **settings), WATER, walls, pos, vel, np.zeros(len(pos), np.int64))


def _droplet():
    """Two particles pressed on the floor (at the push-out distance 0.25 l0), 0.5 l0 apart: the wall
    lattice and the one close neighbour lift n to n0."""
    pos = np.array([[1.0, 0.25 * L0], [1.0 + 0.5 * L0, 0.25 * L0]])
    return pos, np.array([[1.0, 0.0], [1.0, 0.0]])


def test_a_droplet_on_a_wall_is_interior_with_a_pressure_block_fixed_only_by_the_compressibility():
    m = _model(*_droplet())
    m.step()
    assert np.all(m.n > m.s.surface_beta * m.ref.n0_n) and not m.surface.any()
    a = m.pressure_solver.matrix().toarray()
    alpha_dt2 = m.s.compressibility / m.s.dt_max**2
    # Neumann-only block: the mode p1 = p2 has eigenvalue alpha/dt^2, about 1 % of the diagonal
    np.testing.assert_allclose(np.linalg.eigvalsh(a)[0], alpha_dt2, rtol=1e-6)
    assert alpha_dt2 < 0.02 * a[0, 0]


@pytest.mark.parametrize("option", [{"surface_isolated_clusters": True}, {"surface_min_neighbours": 4}])
def test_either_test_makes_the_droplet_free_surface_with_zero_pressure(option):
    m = _model(*_droplet(), **option)
    m.step()
    assert m.surface.all()
    assert np.all(m.p == 0.0)
    assert m.counters.isolated_cluster_particles == (2 if "surface_isolated_clusters" in option else 0)


def test_only_clusters_without_a_free_surface_neighbour_are_added():
    # a chain of three interior particles touching a surface one, and a separate interior pair
    from dfpipe.reservoir.neighbours import NeighbourList
    from dfpipe.reservoir.operators import isolated_clusters_to_surface

    pos = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [10.0, 0.0], [11.0, 0.0]])
    surface = np.array([True, False, False, False, False, False])
    nl = NeighbourList(1.5, 0.0)
    nl.build(pos)
    w = np.ones(int(nl.start[-1]))
    work = np.zeros(6, np.int64), np.zeros(6, bool), np.zeros(6, bool)
    added = isolated_clusters_to_surface(nl.start, nl.nbr, w, surface, *work)
    assert added == 2
    np.testing.assert_array_equal(surface, [True, False, False, False, True, True])
    # pairs of zero weight couple nothing: the chain's link to the surface particle is cut
    surface[:] = [True, False, False, False, False, False]
    w[(nl.nbr[:nl.start[-1]] == 0) | (np.repeat(np.arange(6), np.diff(nl.start)) == 0)] = 0.0
    assert isolated_clusters_to_surface(nl.start, nl.nbr, w, surface, *work) == 5


def test_the_two_tests_flag_nothing_inside_a_block_on_the_floor():
    x, y = np.meshgrid((np.arange(20) + 0.5) * L0, (np.arange(10) + 0.5) * L0)
    pos = np.c_[x.ravel() + 0.5, y.ravel()]
    plain = _model(pos, np.zeros_like(pos))
    limited = _model(pos, np.zeros_like(pos), surface_min_neighbours=4, surface_isolated_clusters=True)
    plain.step()
    limited.step()
    np.testing.assert_array_equal(limited.surface, plain.surface)  # corners and floor rows included


@pytest.mark.parametrize("ratio", [1.0, 2.0])
def test_the_pressure_correction_is_capped_at_ratio_times_the_speed(ratio):
    ustar = np.array([[3.0, 4.0], [0.0, 0.1]])  # |u*| 5 m/s; the second below the floor 1 m/s
    grad = np.array([[0.0, -1e8], [1e8, 0.0]])
    rho = np.array([1000.0, 1000.0])
    vel, pos = np.zeros((2, 2)), np.zeros((2, 2))
    dt, floor = 1e-3, 1.0
    capped = solver._correct(ustar, grad, rho, dt, floor, ratio, vel, pos)
    assert capped == 2
    dv = vel - ustar
    np.testing.assert_allclose(np.hypot(dv[:, 0], dv[:, 1]), [ratio * 5.0, ratio * 1.0], rtol=1e-12)
    np.testing.assert_allclose(pos, dt * dv, rtol=1e-12)  # x moves by dt times the same correction
