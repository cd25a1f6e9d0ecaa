"""The pressure solver that keeps its AMG hierarchy and buffers across steps.

References are independent of the code under test: a direct sparse solve of the reduced
(interior-only) system, and the algebraic properties a CG preconditioner must have.
"""

import numpy as np
import pytest
from scipy.sparse.linalg import spsolve

from dfpipe.reservoir import linear
from dfpipe.reservoir.kernel import make_reference, pair_weights
from dfpipe.reservoir.neighbours import NeighbourList
from dfpipe.reservoir.operators import number_density
from dfpipe.reservoir.walls import WALL_SUMS

pytestmark = pytest.mark.skipif(not linear.AMG_AVAILABLE, reason="pyamg not installed")

REF = make_reference(2.1, 2.1, 2.1)
L0 = 0.01
RE = 2.1 * L0
COEF = REF.lap_coef / L0**2
DT = 1e-3


def block(nx: int, ny: int, jitter: float, seed: int) -> np.ndarray:
    """A square lattice block, each particle moved by up to ``jitter`` l0."""
    x, y = np.meshgrid((np.arange(nx) + 0.5) * L0, (np.arange(ny) + 0.5) * L0)
    pos = np.c_[x.ravel(), y.ravel()]
    return pos + jitter * L0 * np.random.default_rng(seed).uniform(-1.0, 1.0, pos.shape)


def moved(pos: np.ndarray, seed: int) -> np.ndarray:
    """Some steps' worth of motion: a shear of 0.5 l0 over the block plus 0.1 l0 of noise."""
    out = pos + 0.1 * L0 * np.random.default_rng(seed).uniform(-1.0, 1.0, pos.shape)
    out[:, 0] += 0.5 * L0 * pos[:, 1] / pos[:, 1].max()
    return out


def assembled(ps: linear.PressureSolver, pos: np.ndarray, seed: int) -> np.ndarray:
    """Assembles the PPE of a free block (surface from the number density, no walls) with a random
    right-hand side; returns the surface mask."""
    nl = NeighbourList(RE)
    nl.build(pos)
    ws = np.zeros((pos.shape[0], WALL_SUMS))
    nd = np.empty(pos.shape[0])
    w = np.empty(nl.start[-1])
    pair_weights(nl.r[:nl.start[-1]], RE, w)
    number_density(nl.start, w, ws, nd)
    surface = nd < 0.97 * REF.n0_n
    rho = np.full(pos.shape[0], 1000.0)
    ps.assemble(nl, w, surface, rho, COEF, 4.5e-10 / DT**2, REF.n0_lap, COEF * REF.n0_lap, ws)
    b = np.random.default_rng(seed).uniform(0.5, 1.5, pos.shape[0]) * 1e4
    b[surface] = 0.0
    ps.rhs[:] = b
    return surface


def test_kept_hierarchy_meets_the_fresh_residual_on_a_changed_matrix():
    old = block(70, 70, 0.2, 0)  # 4,900 particles
    new = moved(old, 1)  # other pair weights, and surface particles that moved in or out
    ps = linear.PressureSolver(min_unknowns=0)
    surface_old = assembled(ps, old, 2)
    kept = linear.AMGHierarchy(ps.matrix())
    surface = assembled(ps, new, 3)
    a = ps.matrix()
    b = ps.rhs.copy()
    interior = np.flatnonzero(~surface)
    assert a.shape[0] >= linear.AMG_MIN_UNKNOWNS  # solve_spd_amg uses AMG at this size
    assert np.any(surface != surface_old) and np.any(surface)
    # reference: direct solve of the reduced system (interior unknowns, p = 0 on the surface)
    exact = spsolve(a[interior][:, interior].tocsc(), b[interior])
    rtol = 1e-8
    results = {}
    for name, h in (("kept", kept), ("fresh", None)):
        x, it, res = linear.solve_spd_amg(a, b, np.zeros_like(b), rtol, 500, hierarchy=h)
        true_res = np.linalg.norm(b - a @ x) / np.linalg.norm(b)
        assert res <= rtol and true_res <= 1.01 * rtol
        assert np.allclose(x[interior], exact, rtol=0, atol=1e-6 * np.abs(exact).max())
        assert np.abs(x[surface]).max() <= 1e-6 * np.abs(exact).max()
        results[name] = it
    assert results["kept"] <= 2 * results["fresh"] + 2  # still a multigrid rate, not a Jacobi one


def test_kept_v_cycle_is_symmetric_positive_definite_for_another_matrix():
    """What CG needs of a preconditioner B: (B u).v = u.(B v) and u.B u > 0, here for a V-cycle
    built for one matrix and applied with the finest-level matrix of another."""
    ps = linear.PressureSolver(min_unknowns=0)
    pos = block(64, 64, 0.2, 0)
    assembled(ps, pos, 0)
    h = linear.AMGHierarchy(ps.matrix())
    assembled(ps, moved(pos, 4), 0)
    n, nnz = ps.n, ps.nnz
    ptr, idx, dat = ps.indptr[:n + 1], ps.indices[:nnz], ps.data[:nnz]
    linear._inverse_diagonal(ptr, idx, dat, h.dinv[:n])

    def apply(r):
        z = np.empty(n)
        linear._vcycle(h.meta, ptr, idx, dat, h.a_ptr, h.a_idx, h.a_dat, h.p_ptr, h.p_idx, h.p_dat, h.dinv,
                       h.cinv, h.vx, h.vb, r, z)
        return z

    rng = np.random.default_rng(5)
    for _ in range(3):
        u, v = rng.standard_normal(n), rng.standard_normal(n)
        bu, bv = apply(u), apply(v)
        assert abs(bu @ v - u @ bv) <= 1e-10 * np.linalg.norm(bu) * np.linalg.norm(v)
        assert u @ bu > 0.0


def test_surface_rows_give_the_reduced_solution_and_buffers_are_kept():
    ps = linear.PressureSolver(rebuild_iterations=10**6, min_unknowns=0)
    pos = block(66, 66, 0.2, 6)
    surface = assembled(ps, pos, 7)
    a, b = ps.matrix(), ps.rhs.copy()
    interior = np.flatnonzero(~surface)
    exact = spsolve(a[interior][:, interior].tocsc(), b[interior])
    p = np.full(pos.shape[0], 123.0)  # the previous pressure: nonzero also where the surface is now
    _, res = ps.solve(p, 1e-9, 500)
    assert res <= 1e-9 and ps.builds == 1
    assert np.all(p[surface] == 0.0)
    assert np.allclose(p[interior], np.maximum(exact, 0.0), rtol=0, atol=1e-6 * np.abs(exact).max())
    # the next step of the same size: same arrays, same hierarchy
    arrays = (ps.indptr, ps.indices, ps.data, ps.vectors)
    assembled(ps, moved(pos, 8), 9)
    ps.solve(p, 1e-9, 500)
    assert all(x is y for x, y in zip(arrays, (ps.indptr, ps.indices, ps.data, ps.vectors)))
    assert ps.builds == 1 and ps.solves == 2
    # a particle count change rebuilds; rebuild_iterations = 0 rebuilds every solve
    assembled(ps, block(66, 65, 0.2, 8), 9)
    ps.solve(p[:66 * 65], 1e-9, 500)
    assert ps.builds == 2
    every = linear.PressureSolver(rebuild_iterations=0, min_unknowns=0)
    for seed in (10, 11):
        assembled(every, pos, seed)
        every.solve(np.zeros(pos.shape[0]), 1e-9, 500)
    assert every.builds == 2


def test_jacobi_path_solves_the_same_system():
    ps = linear.PressureSolver(use_amg=False)
    pos = block(40, 40, 0.2, 12)
    surface = assembled(ps, pos, 13)
    a, b = ps.matrix(), ps.rhs.copy()
    interior = np.flatnonzero(~surface)
    exact = spsolve(a[interior][:, interior].tocsc(), b[interior])
    p = np.zeros(pos.shape[0])
    it, res = ps.solve(p, 1e-10, 5000)
    assert res <= 1e-10 and ps.builds == 0 and it > 0
    assert np.allclose(p[interior], np.maximum(exact, 0.0), rtol=0, atol=1e-6 * np.abs(exact).max())


def test_mps_steps_with_the_kept_hierarchy_match_jacobi_to_solver_tolerance():
    """A dam-break column above the AMG cut-off: 8 steps with a hierarchy built once against
    the same steps with the Jacobi-PCG (both to rtol 1e-9)."""
    from dfpipe.reservoir.solver import MPS, Materials, Settings
    from dfpipe.reservoir.walls import Walls

    pos = block(50, 82, 0.0, 0)  # 4,100 particles
    walls = Walls.from_polylines([([(0, 1.0), (0, 0), (1.0, 0), (1.0, 1.0)], 0)])
    mat = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, 1e-3]), np.zeros(2))
    runs = {}
    for pre in ("amg", "jacobi"):
        s = Settings(l0=L0, dt_max=1e-3, courant=0.2, pressure_rtol=1e-9, pressure_preconditioner=pre,
                     amg_rebuild_iterations=10**6)
        m = MPS(s, mat, walls, pos.copy(), np.zeros_like(pos), np.zeros(len(pos), int))  # MPS moves its input
        for _ in range(8):
            m.step()
        runs[pre] = m
    a, j = runs["amg"], runs["jacobi"]
    assert a.pressure_solver.builds == 1 and j.pressure_solver.builds == 0
    assert a.pressure_solver.iterations < j.pressure_solver.iterations / 5
    assert np.abs(a.p - j.p).max() <= 1e-8 * j.p.max()  # measured 5e-12
    assert np.abs(a.pos - j.pos).max() <= 1e-11 * L0
