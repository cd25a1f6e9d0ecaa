"""Neighbour search and wall contacts of the reservoir MPS against brute-force references."""

import numpy as np
import pytest

from dfpipe.reservoir import neighbours
from dfpipe.reservoir.neighbours import NeighbourList
from dfpipe.reservoir.walls import Contacts, Walls


def _brute_pairs(pos, re, period=0.0):
    d = pos[None, :, :] - pos[:, None, :]
    if period:
        d[..., 0] -= period * np.round(d[..., 0] / period)
    r2 = (d**2).sum(axis=2)
    np.fill_diagonal(r2, np.inf)
    return {(i, j) for i, j in zip(*np.nonzero(r2 < re * re))}, d


@pytest.mark.parametrize("counting", [False, True])
@pytest.mark.parametrize("period", [0.0, 1.0])
def test_neighbour_list_holds_exactly_the_pairs_within_the_radius(counting, period, monkeypatch):
    rng = np.random.default_rng(3)
    pos = rng.random((400, 2)) * [1.0, 0.6]
    re = 0.071
    if counting:  # the two-pass search of the parallel build, taken whatever the thread count
        monkeypatch.setattr(neighbours, "SERIAL_BELOW", 0)
        monkeypatch.setattr(neighbours, "parallel_chosen", lambda: True)
    nl = NeighbourList(re, period)
    nl.build(pos)
    expected, d = _brute_pairs(pos, re, period)
    got = set()
    for i in range(len(pos)):
        for q in range(nl.start[i], nl.start[i + 1]):
            j = nl.nbr[q]
            got.add((i, j))
            assert nl.rx[q] == pytest.approx(d[i, j, 0], abs=1e-15)
            assert nl.ry[q] == pytest.approx(d[i, j, 1], abs=1e-15)
            assert nl.r[q] == pytest.approx(np.hypot(*d[i, j]), abs=1e-15)
    assert got == expected
    assert nl.start[-1] == len(expected)
    for i in range(len(pos)):  # the order of each row is part of the contract (sums in a fixed order)
        assert list(nl.nbr[nl.start[i]:nl.start[i + 1]]) == _visit_order(pos, i, re, period, d)


def _visit_order(pos, i, re, period, d):
    """Neighbours of i in the documented order: cell rows y-1, y, y+1; in each row the cells x-1,
    x, x+1 (periodic: wrapped, each cell once); within a cell by particle index."""
    if period:
        ncx = max(1, int(period / re))
        cell_x = period / ncx
        if ncx < 3:
            ncx, cell_x = 1, period
        cx = np.minimum(np.maximum(((pos[:, 0] % period) / cell_x).astype(int), 0), ncx - 1)
    else:
        cell_x = re
        ncx = int((pos[:, 0].max() - pos[:, 0].min()) / re) + 1
        cx = np.minimum(((pos[:, 0] - pos[:, 0].min()) / re).astype(int), ncx - 1)
    cy = ((pos[:, 1] - pos[:, 1].min()) / cell_x).astype(int)  # periodic lists use the x cell size in y too
    order = []
    for oy in (-1, 0, 1):
        seen = set()
        for ox in (-1, 0, 1):
            x = (cx[i] + ox) % ncx if period else cx[i] + ox
            if x in seen:
                continue
            seen.add(x)
            for j in np.nonzero((cy == cy[i] + oy) & (cx == x))[0]:
                if j != i and (d[i, j] ** 2).sum() < re * re:
                    order.append(int(j))
    return order


def test_periodic_neighbour_list_with_fewer_than_three_cells_sees_each_pair_once():
    rng = np.random.default_rng(5)
    re = 0.071
    pos = rng.random((120, 2)) * [0.15, 0.4]  # period 0.15 m: two cells of re, so one periodic cell
    nl = NeighbourList(re, 0.15)
    nl.build(pos)
    expected, d = _brute_pairs(pos, re, 0.15)
    got = [(i, int(j)) for i in range(len(pos)) for j in nl.nbr[nl.start[i]:nl.start[i + 1]]]
    assert len(got) == len(set(got)) and set(got) == expected


def _brute_contacts(p, seg, reach):
    """Face contacts (foot point on the segment, signed distance in (-0.33 reach, reach)), else the
    nearest convex end point on a segment's fluid side within reach."""
    faces, corner = [], None
    for ax, ay, bx, by in seg:
        t_vec = np.array([bx - ax, by - ay])
        length = np.hypot(*t_vec)
        normal = np.array([-t_vec[1], t_vec[0]]) / length
        rel = p - [ax, ay]
        t = rel @ t_vec / length**2
        if 0 <= t <= 1:
            sd = rel @ normal
            if -0.33 * reach < sd < reach:
                faces.append(sd)
        else:
            end = np.array([ax, ay]) if t < 0 else np.array([bx, by])
            dist = np.hypot(*(p - end))
            if 0 < dist < reach and (p - end) @ normal > 0 and (corner is None or dist < corner):
                corner = dist
    return faces[:4] if faces else ([corner] if corner is not None else [])


def test_wall_contacts_match_the_plain_rule_for_every_particle():
    # a basin with an embankment: long and short segments, inside and outside corners
    walls = Walls.from_polylines([([(0, 1.5), (0, 0.5), (3, 0), (4, 0), (4.3, 0.3), (4.45, 0.3), (4.75, 0),
                                    (6, 0)], 0)])
    rng = np.random.default_rng(7)
    pos = np.c_[rng.uniform(-0.2, 6.2, 3000), rng.uniform(-0.1, 1.6, 3000)]
    reach = 0.042
    c = Contacts()
    c.update(pos, walls, reach)
    for i in range(len(pos)):
        expected = _brute_contacts(pos[i], walls.seg, reach)
        assert c.count[i] == len(expected), i
        assert np.allclose(c.dist[i, :c.count[i]], expected, rtol=0, atol=1e-14), i
    assert (c.count > 0).sum() > 100  # the sample reaches the walls


def test_kept_viscosity_buffers_give_the_fresh_solution_after_the_particle_set_changes():
    """The implicit viscous step keeps its CSR and CG arrays between steps: after a larger and then
    a smaller particle set, a kept solver must solve exactly as a fresh one, and the solution must
    satisfy the system (checked with the scipy copy of the matrix)."""
    from dfpipe.reservoir import linear
    from dfpipe.reservoir.kernel import pair_weights

    def system(nx, ny):
        x, y = np.meshgrid(np.arange(nx) * 0.01, np.arange(ny) * 0.01)
        pos = np.c_[x.ravel(), y.ravel()] + np.random.default_rng(nx).uniform(-1e-3, 1e-3, (nx * ny, 2))
        nl = NeighbourList(0.021)
        nl.build(pos)
        w = np.empty(nl.start[-1])
        pair_weights(nl.r[:nl.start[-1]], 0.021, w)
        eta = np.linspace(1.0, 300.0, len(pos))
        return nl, w, eta, np.full(len(pos), 1500.0), np.zeros((len(pos), 12)), np.sin(pos[:, 0] * 50) * 1e3

    kept = linear.ViscositySolver()
    for nx, ny in ((10, 8), (16, 14), (9, 7)):
        nl, w, eta, rho, ws, b = system(nx, ny)
        kept.assemble(nl, w, eta, rho, 2.0, ws)
        x_kept = np.zeros(len(b))
        kept.solve(b, x_kept, 1e-10, 1000)
        fresh = linear.ViscositySolver()
        fresh.assemble(nl, w, eta, rho, 2.0, ws)
        x_fresh = np.zeros(len(b))
        it, res = fresh.solve(b, x_fresh, 1e-10, 1000)
        assert np.array_equal(x_kept, x_fresh)
        a = linear.viscosity_matrix(nl, w, eta, rho, 2.0, ws)
        assert res <= 1e-10 and np.linalg.norm(a @ x_fresh - b) <= 1e-9 * np.linalg.norm(b)
