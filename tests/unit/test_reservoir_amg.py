"""The AMG-preconditioned CG solves a pressure-Poisson-like system like a direct solver does."""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from dfpipe.reservoir import linear


def poisson_2d(n: int) -> sp.csr_matrix:
    """5-point Laplacian with Dirichlet rows (SPD), n*n unknowns: the PPE's structure."""
    t = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    eye = sp.identity(n)
    return (sp.kron(eye, t) + sp.kron(t, eye)).tocsr()


def test_amg_cg_matches_direct_solve_above_the_cutoff():
    a = poisson_2d(80)  # 6400 unknowns, above AMG_MIN_UNKNOWNS
    assert a.shape[0] >= linear.AMG_MIN_UNKNOWNS
    rng = np.random.default_rng(1)
    b = rng.standard_normal(a.shape[0])
    x, it, res = linear.solve_spd_amg(a, b, np.zeros_like(b), 1e-10, 500)
    exact = spsolve(a.tocsc(), b)
    assert res <= 1e-10 and it < 50  # multigrid: few iterations where Jacobi needs hundreds
    assert np.allclose(x, exact, rtol=0, atol=1e-7 * np.abs(exact).max())
