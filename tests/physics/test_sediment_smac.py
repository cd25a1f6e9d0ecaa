"""SMAC fluid without particles: laminar half-channel Poiseuille (g_f, no-slip bottom, free-slip
top) and impulsively started Couette against their exact profiles, with the observed order;
discrete continuity with a changing porosity; bad input."""

import math

import numpy as np
import pytest

from dfpipe.errors import InputError, SolverError
from dfpipe.sediment.smac import Fluid, Grid


def _poiseuille_error(ny):
    g = Grid(4, ny, 1.0, 1.0, 1.0)
    f = Fluid(g, nu=1.0, rho=1.0, g_f=1.0)
    t_end = 6.0  # slowest mode decays as exp(-(pi/2)^2 t): 4e-7 left
    n = int(math.ceil(t_end / (0.45 / (1 / g.dx**2 + 1 / g.dy**2))))
    for _ in range(n):
        f.step(t_end / n)
    y = g.yc
    exact = y - 0.5 * y * y  # g_f / nu (H y - y^2 / 2)
    return float(np.abs(f.mean_profile() - exact).max() / exact.max()), f


def test_poiseuille_half_channel_second_order():
    e8, _ = _poiseuille_error(8)
    e16, f = _poiseuille_error(16)
    order = math.log2(e8 / e16)
    # measured: 3.92e-3, 9.78e-4, order 2.00
    assert e16 < 1.2e-3
    assert 1.9 < order < 2.1
    assert np.abs(f.v).max() < 1e-12
    assert np.ptp(f.u, axis=0).max() < 1e-12  # stays x-uniform


def _couette_error(ny, t_end=0.05):
    g = Grid(4, ny, 1.0, 1.0, 1.0)
    f = Fluid(g, nu=1.0, rho=1.0, top="moving", u_top=1.0)
    n = int(math.ceil(t_end / (0.2 / (1 / g.dx**2 + 1 / g.dy**2))))
    for _ in range(n):
        f.step(t_end / n)
    y = g.yc
    k = np.arange(1, 400)[:, None]
    exact = y + np.sum(-2.0 * (-1.0) ** (k + 1) / (k * math.pi) * np.sin(k * math.pi * y)
                       * np.exp(-(k * math.pi) ** 2 * t_end), axis=0)
    return float(np.abs(f.mean_profile() - exact).max())


def test_couette_start_up_second_order():
    e = [_couette_error(n) for n in (8, 16, 32)]
    orders = [math.log2(e[i] / e[i + 1]) for i in range(2)]
    # measured: errors 3.52e-3, 6.04e-4, 1.38e-4 (of the lid speed); orders 2.54, 2.13
    assert e[-1] < 2e-4
    assert all(1.9 < o < 2.7 for o in orders)


def test_continuity_with_changing_porosity_to_round_off():
    g = Grid(8, 10, 0.02, 0.025, 0.01)
    f = Fluid(g, nu=1e-6, g_f=1.0, closure="mixing_length")
    rng = np.random.default_rng(1)
    x = (np.arange(8)[:, None] + 0.5) / 8
    f.eps = 0.7 + 0.2 * np.sin(2 * math.pi * x) * np.exp(-((g.yc[None, :] - 0.005) / 0.004) ** 2)
    for k in range(1, 20):
        eps = 0.7 + 0.2 * np.sin(2 * math.pi * (x + 0.01 * k)) * np.exp(-((g.yc[None, :] - 0.005) / 0.004) ** 2)
        eps = eps + 0.0 * rng.random(eps.shape)
        f.step(1e-4, eps_new=eps)
        assert f.last_continuity < 1e-9 * (0.2 / 1e-4)  # relative to |d eps/dt|
    assert np.abs(f.v).max() > 0


def test_bad_input():
    g = Grid(4, 4, 1.0, 1.0, 1.0)
    f = Fluid(g, nu=1.0)
    with pytest.raises(InputError, match="porosity"):
        f.step(1e-3, eps_new=np.zeros((4, 4)))
    with pytest.raises(SolverError, match="exceeds"):
        f.step(10.0)
    with pytest.raises(InputError):
        Grid(0, 4, 1.0, 1.0)
    with pytest.raises(InputError):
        Fluid(g, nu=-1.0)
    # g_f = 0 with nothing else: nothing moves
    for _ in range(10):
        f.step(1e-3)
    assert np.abs(f.u).max() == 0.0 and np.abs(f.v).max() == 0.0
