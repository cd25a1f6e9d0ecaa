"""Kano's micropolar incline model (dfpipe.granular.micropolar): the Bagnold limit where couple
stresses vanish (dfpipe.analytic.granular), the observed grid-convergence order, the smooth-base
Navier slip, scale invariance and finiteness for stiff parameters, and clear input errors."""

import math

import numpy as np
import pytest

from dfpipe.analytic import granular as an
from dfpipe.errors import InputError
from dfpipe.granular import micropolar as mp

H, THETA = 0.3, 25.0
# Yokota, Iwai & Naito (2026): a = 0.01 m, rho = 1515 kg m-3, rho_p = 2650, e = 0.1, mu = 1
PAPER = dict(a=0.01, rho=1515.0, rho_p=2650.0, mu=1.0, e=0.1, nu_max=0.64)


def bagnold(p, h=H):
    """Bagnold profile with the solution's A and the analytic slip u_b = l_s d A sqrt(h)."""
    a = p.info["a_over_h"] * h
    ub = 0.0 if p.base == "rough" else p.slip_length * 2.0 * a * p.bagnold_coefficient * math.sqrt(h)
    return an.bagnold_velocity(p.y, h, p.bagnold_coefficient, ub)


def test_stiffness_is_eq7():
    m = mp.Material(T=299.4, **PAPER)
    gap = 2 * 0.01 * ((0.64 / (1515 / 2650)) ** (1 / 3) - 1)
    base = 299.4 * 0.01**3 * 1515 / gap
    fric = 2 * math.sqrt(6) * 1.0 * 0.1 * base / 15
    coll = math.sqrt(10) * math.sqrt(299.4) * base / 50 * 0.1 * 0.9**2 / 1.1
    assert m.gap == pytest.approx(gap, rel=1e-14)
    assert m.stiffness_parts() == pytest.approx((fric, coll), rel=1e-14)
    assert m.stiffness == pytest.approx(67.0, abs=0.05)  # granular-rheology notes, table of sec. 4.1
    explicit = mp.Material(T=299.4, r=0.021, r0=0.0201, **{**PAPER, "nu_max": 0.5})  # r given: nu_max unused
    assert explicit.gap == pytest.approx(0.0009, rel=1e-12)


@pytest.mark.parametrize("base, a, tol", [("smooth", 0.01, 1e-3), ("smooth", 0.003, 2e-4), ("rough", 0.0003, 1e-3)])
def test_bagnold_limit_where_couple_stresses_vanish(base, a, tol):
    """u = u_b + (2/3) A [h^1.5 - (h - y)^1.5]: max error over the depth, relative to the surface
    speed, measured 0.095 % (smooth, a/h = 1/30), 0.015 % (smooth, 1/100), 0.052 % (rough,
    1/1000; the rough base's spin layer offsets the bulk by ~ 0.5 a/h)."""
    p = mp.solve(mp.Material(T=364.4, **{**PAPER, "a": a}), H, THETA, base=base, slip_length=1.0)
    ref = bagnold(p)
    err = np.max(np.abs(p.u - ref)) / ref[-1]
    assert err < tol
    # the exact discrete stress: rho g sin(theta) (h - y) at every face
    s = 1515.0 * 9.81 * math.sin(math.radians(THETA)) * (H - p.y_face)
    assert np.allclose(p.shear_stress, s, rtol=1e-9, atol=1e-9 * s[0])


def test_bagnold_error_falls_with_a_over_h():
    errs = []
    for a in (0.01, 0.003):
        p = mp.solve(mp.Material(T=364.4, **{**PAPER, "a": a}), H, THETA, base="rough")
        ref = bagnold(p)
        errs.append(np.max(np.abs(p.u - ref)) / ref[-1])
    assert errs[0] == pytest.approx(0.0176, abs=0.001)  # -1.7 % at u(h), as the notes' solve_bvp found
    assert errs[1] < 0.35 * errs[0]  # about first order in a/h


def test_matches_independent_solve_bvp_numbers():
    """The notes' scipy solve_bvp solutions (granular-rheology notes sec. 4.2; 400 nodes, tol 1e-4)."""
    smooth = mp.solve(mp.Material(T=364.4, **PAPER), H, THETA, base="smooth", slip_length=1.0)
    assert smooth.u[0] == pytest.approx(0.3837, abs=2e-4)
    assert np.interp(0.15, smooth.y, smooth.u) == pytest.approx(2.8721, abs=1e-3)
    assert smooth.u[-1] == pytest.approx(4.2325, abs=1e-3)
    rough = mp.solve(mp.Material(T=299.4, **PAPER), H, THETA, base="rough")
    assert rough.u[-1] == pytest.approx(4.325, abs=2e-3)
    assert rough.omega[-1] == pytest.approx(-1.24, abs=0.01)
    assert np.interp(0.01, rough.y, rough.omega) == pytest.approx(-9.2, abs=0.1)


@pytest.mark.parametrize("base", ["rough", "smooth"])
def test_observed_grid_convergence_order_is_two(base):
    """Successive refinements of 150..2400 cells: the max nodal change of u on the coarse
    nodes falls by 2^p with p measured 1.92-2.00 (rough) and 1.86-1.99 (smooth)."""
    m = mp.Material(T=364.4, **PAPER)
    profs = [mp.solve(m, H, THETA, base=base, slip_length=1.0, cells=n) for n in (150, 300, 600, 1200, 2400)]
    d = np.array([np.max(np.abs(c.u - f.u[::2])) for c, f in zip(profs, profs[1:])])
    order = np.log2(d[:-1] / d[1:])
    assert np.all(order[1:] > 1.8), order
    assert order[-1] == pytest.approx(2.0, abs=0.1)


@pytest.mark.parametrize("slip", [0.0, 1.0, 5.0])
def test_smooth_base_navier_slip_holds(slip):
    """u(0) = l_s d u'(0) with d = 2a, omega'(0) = 0, and the slip speed is the Bagnold one
    l_s d A sqrt(h) (within the a/h effect)."""
    m = mp.Material(T=299.4, **PAPER)
    p = mp.solve(m, H, THETA, base="smooth", slip_length=slip, cells=2400)
    assert p.base_speed == pytest.approx(slip * 0.02 * p.base_shear_rate, rel=1e-10, abs=1e-12)
    dy = p.y[1]
    dom0 = (-3 * p.omega[0] + 4 * p.omega[1] - p.omega[2]) / (2 * dy)
    assert abs(dom0) < 1e-3 * np.max(np.abs(np.diff(p.omega))) / dy
    assert p.base_shear_rate == pytest.approx(p.bagnold_coefficient * math.sqrt(H), rel=5e-3)
    if slip:
        assert p.base_speed == pytest.approx(slip * 0.02 * p.bagnold_coefficient * math.sqrt(H), rel=5e-3)


@pytest.mark.parametrize("kw", [dict(rho=0.6399 * 2650), dict(T=1e5), dict(e=1.0), dict(e=1e-6, mu=1e-6),
                                dict(a=0.1), dict(rho=0.05 * 2650)])
def test_stiff_parameters_stay_finite_and_scale(kw):
    """C from 1e-7 to 1e5 times the paper's (solid fraction at nu_max - 1e-4, huge T, e = 1, ...):
    finite, converged, and u / (A h^1.5) the same as for the paper's C (the steady problem
    depends on a/h and the base only)."""
    ref = mp.solve(mp.Material(T=299.4, **{**PAPER, "a": kw.get("a", 0.01)}), H, THETA, base="rough", cells=600)
    p = mp.solve(mp.Material(T=kw.pop("T", 299.4), **{**PAPER, **kw}), H, THETA, base="rough", cells=600)
    for arr in (p.u, p.omega, p.w, p.shear_stress, p.couple_stress):
        assert np.all(np.isfinite(arr))
    scale = p.bagnold_coefficient * H**1.5
    assert np.allclose(p.u / scale, ref.u / (ref.bagnold_coefficient * H**1.5), rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("kw, key", [(dict(e=0.0), "e"), (dict(e=1.2), "e"), (dict(e=float("nan")), "e"),
                                     (dict(T=0.0), "T"), (dict(T=-3.0), "T"), (dict(T=float("inf")), "T"),
                                     (dict(rho=0.64 * 2650), "rho"), (dict(rho=0.7 * 2650), "rho"),
                                     (dict(a=-0.01), "a"), (dict(mu=-1.0), "mu"), (dict(r=0.02, r0=0.02), "r"),
                                     (dict(zeta_deg=0.0), "zeta_deg"), (dict(mu=0.0, e=1.0), "e")])
def test_nonphysical_material_is_an_input_error(kw, key):
    with pytest.raises(InputError) as exc:
        mp.Material(**{**PAPER, "T": 300.0, **kw})
    assert exc.value.key == key


@pytest.mark.parametrize("kw, key", [(dict(h=0.0), "h"), (dict(h=float("nan")), "h"), (dict(theta_deg=0.0), "theta_deg"),
                                     (dict(theta_deg=95.0), "theta_deg"), (dict(base="sticky"), "base"),
                                     (dict(base="smooth"), "slip_length"),
                                     (dict(base="smooth", slip_length=-1.0), "slip_length"), (dict(h=0.005), "a")])
def test_bad_solve_input_is_an_input_error(kw, key):
    args = {"h": H, "theta_deg": THETA, **kw}
    with pytest.raises(InputError) as exc:
        mp.solve(mp.Material(T=300.0, **PAPER), **args)
    assert exc.value.key == key


def test_continuation_from_a_previous_profile_and_the_spin_balance():
    """Starting from a coarse solution converges to the same profile in fewer steps; on the smooth
    base no couple stress leaves the layer, so the antisymmetric stress integrates to zero:
    int w (u'/2 + omega) dy = 0 (the discrete spin rows sum to it exactly)."""
    m = mp.Material(T=299.4, **PAPER)
    coarse = mp.solve(m, H, THETA, base="smooth", slip_length=2.0, cells=300)
    cold = mp.solve(m, H, THETA, base="smooth", slip_length=2.0, cells=1200)
    warm = mp.solve(m, H, THETA, base="smooth", slip_length=2.0, cells=1200, initial=coarse)
    assert np.allclose(warm.u, cold.u, rtol=0, atol=1e-10 * cold.u[-1])
    assert warm.iterations < cold.iterations
    dy = cold.y[1]
    du = np.gradient(cold.u, dy, edge_order=2)
    src = cold.w * (0.5 * du + cold.omega)
    weights = np.full(cold.y.size, dy)
    weights[[0, -1]] = 0.5 * dy
    scale = np.sum(np.abs(src) * weights)
    assert abs(np.sum(src * weights)) < 1e-9 * scale
