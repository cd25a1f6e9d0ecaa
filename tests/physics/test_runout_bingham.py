"""Exact (plug-flow) Bingham resistance of the runout: the basal stress against an independent
integral of the Bingham velocity profile and numpy's cubic roots, its limits, the implicit
friction step, and flows on a slope against the steady plug-flow speed, the velocity ODE and
the stopping thickness h_stop = tau_y / (rho g sin theta)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from dfpipe.runout import bed, params, physics
from dfpipe.runout.simulate import simulate
from dfpipe.runout.cases import inclined_plane
from dfpipe.scene import validate

RHO, G, THETA = 2000.0, 9.81, 20.0
SIN, COS = math.sin(math.radians(THETA)), math.cos(math.radians(THETA))
H_STOP = 0.5
TAU_Y = RHO * G * SIN * H_STOP  # 3355.6 Pa: a layer thinner than 0.5 m cannot flow on 20 deg


def profile_mean_speed(tau_b, tau_y, eta, h):
    """Depth-averaged speed of a Bingham layer with basal stress tau_b, by quadrature of its
    velocity profile: tau(z) = tau_b (1 - z/h), du/dz = (tau - tau_y)/eta where tau > tau_y
    (a plug above); mean of u = (1/h) int_0^h (h - z) du/dz dz."""
    z0 = h * (1.0 - tau_y / tau_b)
    val, _ = quad(lambda z: (h - z) * (tau_b * (1.0 - z / h) - tau_y) / eta, 0.0, z0, epsabs=0.0, epsrel=1e-13)
    return val / h


def cubic_root(tau_y, eta, s, h, q=1.0):
    """Largest real root of 2 q T^3 - 3 (tau_y + 2 eta s / h) T^2 + tau_y^3 (numpy)."""
    return np.roots([2.0 * q, -3.0 * (tau_y + 2.0 * eta * s / h), 0.0, tau_y**3]).real.max()


@pytest.mark.parametrize("tau_y,eta,h,u", [(3355.6, 3000.0, 1.0, 0.24), (100.0, 1.0, 0.2, 5.0),
                                           (500.0, 50.0, 0.05, 0.01), (30.0, 0.4, 2.0, 12.0),
                                           (1e4, 10.0, 0.5, 1e-4)])
def test_plug_stress_inverts_the_velocity_profile_integral(tau_y, eta, h, u):
    ref = brentq(lambda t: profile_mean_speed(t, tau_y, eta, h) - u, tau_y, 1.5 * tau_y + 3 * eta * u / h + 1.0,
                 xtol=1e-14, rtol=1e-14)
    t = physics.bingham_plug_stress(tau_y, eta, u, h, 1.0)
    assert t == pytest.approx(ref, rel=1e-9)
    assert profile_mean_speed(t, tau_y, eta, h) == pytest.approx(u, rel=1e-8)


def test_plug_stress_matches_numpy_roots_also_for_the_implicit_step():
    rng = np.random.default_rng(3)
    for _ in range(200):
        tau_y, eta = 10 ** rng.uniform(0, 4), 10 ** rng.uniform(-2, 3)
        h, s, q = 10 ** rng.uniform(-2, 0.5), 10 ** rng.uniform(-3, 1.5), 1.0 + 10 ** rng.uniform(-4, 3)
        if 2.0 * eta * s / (h * tau_y) < 2.0 * (q - 1.0) / 3.0:
            q = 1.0  # no root >= tau_y: that particle stops before the cubic is solved
        t = physics.bingham_plug_stress(tau_y, eta, s, h, q)
        assert t >= tau_y
        assert t == pytest.approx(cubic_root(tau_y, eta, s, h, q), rel=1e-9)


def test_plug_stress_limits():
    eta, h, u = 20.0, 0.3, 2.0
    newton = 3.0 * eta * u / h
    assert physics.bingham_plug_stress(0.0, eta, u, h, 1.0) == pytest.approx(newton, rel=1e-15)
    assert physics.bingham_plug_stress(1e-6 * newton, eta, u, h, 1.0) == pytest.approx(newton, rel=1e-5)
    tau_y = 400.0
    assert physics.bingham_plug_stress(tau_y, eta, 1e-12, h, 1.0) == pytest.approx(tau_y, rel=1e-5)
    assert physics.bingham_plug_stress(tau_y, eta, 0.0, h, 1.0) == pytest.approx(tau_y, rel=1e-7)
    assert physics.bingham_plug_stress(tau_y, 0.0, u, h, 1.0) == tau_y  # rigid-plastic
    # fast flow: the linear law 1.5 tau_y + 3 eta u / h is the asymptote, from above
    t = physics.bingham_plug_stress(tau_y, eta, 50.0, h, 1.0)
    lin = 1.5 * tau_y + 3.0 * eta * 50.0 / h
    assert t < lin and (lin - t) == pytest.approx(tau_y**3 / (2.0 * t * t), rel=1e-6)


def test_kick_stops_but_never_reverses_and_is_backward_euler():
    """Flat bed, no forces: the kick is the friction step alone. Speeds below dt tau_y/(rho h)
    stop exactly; the others keep their direction and satisfy s = s0 - dt T(s) / (rho h)."""
    n, dt, tau_y, eta = 400, 0.05, 800.0, 30.0
    rng = np.random.default_rng(5)
    h = rng.uniform(0.01, 1.0, n)
    ang = rng.uniform(0, 2 * np.pi, n)
    s0 = 10 ** rng.uniform(-3, 1.3, n)
    ux, uy, uz = s0 * np.cos(ang), s0 * np.sin(ang), np.zeros(n)
    ux0, uy0 = ux.copy(), uy.copy()
    zero = np.zeros(n)
    bed_at = bed.BedSample(zero, zero, zero, np.ones(n), np.full(n, G), np.zeros(n, np.int64))
    law = physics.BasalLaw(physics.BINGHAM_EXACT, tau_y, eta, RHO, G, 1e-4)
    physics.kick(ux, uy, uz, zero, zero, bed_at, h, n, dt, law, np.ones(n))
    s = np.hypot(ux, uy)
    stop = s0 <= dt * tau_y / (RHO * h)
    assert stop.any() and (~stop).any()
    assert np.all(s[stop] == 0.0)
    assert np.all(ux * ux0 + uy * uy0 >= 0.0) and np.all(s <= s0)
    mov = ~stop
    assert np.allclose(ux[mov] * uy0[mov], uy[mov] * ux0[mov], rtol=0, atol=1e-12)  # same direction
    t_new = np.array([cubic_root(tau_y, eta, si, hi) for si, hi in zip(s[mov], h[mov])])
    assert np.allclose(s[mov], s0[mov] - dt * t_new / (RHO * h[mov]), rtol=1e-8, atol=1e-12)


def test_entrainment_demand_uses_the_plug_flow_stress():
    n, s, h = 3, np.array([0.5, 2.0, 6.0]), np.array([0.2, 0.5, 1.0])
    demand = np.zeros(n)
    vol = np.ones(n)
    zero = np.zeros(n)
    bed_at = bed.BedSample(zero, zero, zero, np.ones(n), np.full(n, G), np.zeros(n, np.int64))
    law = physics.BasalLaw(physics.BINGHAM_EXACT, 800.0, 30.0, RHO, G, 1e-4)
    strength = physics.BedStrength(left=np.ones(1), tan_phi=0.0, cohesion=0.0, pore_pressure_ratio=0.0,
                                   density=2000.0, basal_velocity_factor=1.0, min_speed=0.1)
    physics.entrainment_demand(s, zero, zero, vol, h, bed_at, n, 0.1, law, strength, demand, np.ones(n))
    tau_b = np.array([cubic_root(800.0, 30.0, si, hi) for si, hi in zip(s, h)])
    assert np.allclose(demand, tau_b / (2000.0 * s) * 0.1 * vol / h, rtol=1e-9)  # cohesionless, frictionless bed


def test_scene_key_selects_the_exact_law():
    exact = params.from_scene({"runout": {"friction": {"model": "bingham", "bingham_law": "exact"}}})
    approx = params.from_scene({"runout": {"friction": {"model": "bingham"}}})
    assert exact.model == physics.BINGHAM_EXACT and approx.model == physics.BINGHAM
    assert (exact.p0, exact.p1) == (approx.p0, approx.p1) == (500.0, 50.0)


def slope_run(h0, law, eta, end, release_length=30.0, width=30.0, max_dt=0.5, ke_ratio=None):
    terrain = inclined_plane(THETA, release_length + 20.0, width, 1.0, release_length, h0)
    runout = {"density": RHO, "particles": {"spacing": 0.5, "split_stretch_ratio": 0.0},
              "friction": {"model": "bingham", "bingham_law": law, "tau_y_pa": TAU_Y, "eta_b_pa_s": eta},
              "time": {"end_time": end, "output_interval": end / 4, "max_dt": max_dt},
              "stop_at_rest": {"enabled": ke_ratio is not None, "kinetic_energy_ratio": ke_ratio or 0.01}}
    return simulate(terrain, {"name": "bingham", "runout": validate(runout, "runout.schema.yaml", "test")},
                    snapshots=True)


def interior(snap, s_mid):
    """Particles of the layer's middle, which the edge rarefactions have not reached."""
    sel = (np.abs(snap["x"] / COS - s_mid) < 4.0) & (np.abs(snap["y"]) < 4.0)
    speed = np.sqrt(snap["ux"] ** 2 + snap["uy"] ** 2 + snap["uz"] ** 2)
    return speed[sel], snap["depth"][sel] * COS


def test_uniform_layer_follows_the_velocity_ode_to_the_steady_plug_flow_speed():
    """A 1 m layer (2 h_stop) on 20 deg: the interior obeys du/dt = g sin - tau_b(u)/(rho h),
    solved here with scipy and numpy's cubic roots, and ends at the steady uniform Bingham
    speed u = h T (1 - x)^2 (2 + x) / (6 eta), T = rho g h sin, x = tau_y / T."""
    eta = 3000.0
    res = slope_run(1.0, "exact", eta, 2.0, max_dt=0.02)
    _, h = interior(res.snapshots[0], 15.0)
    hm = float(h.mean())
    assert hm == pytest.approx(1.0, rel=0.02)  # the SPH depth of the seeded lattice
    ode = solve_ivp(lambda t, u: [G * SIN - cubic_root(TAU_Y, eta, max(u[0], 0.0), hm) / (RHO * hm)], (0.0, 2.0),
                    [0.0], dense_output=True, rtol=1e-10, atol=1e-12)
    for snap in res.snapshots[1:]:
        speed, h = interior(snap, 15.0)
        assert np.ptp(h) < 1e-5 * hm  # uniform: no pressure gradient inside
        assert speed.mean() == pytest.approx(ode.sol(snap["time"])[0], rel=0.015)  # backward Euler, dt 0.02 s
    t = RHO * G * SIN * hm
    x = TAU_Y / t
    steady = hm * t * (1 - x) ** 2 * (2 + x) / (6 * eta)
    assert speed.mean() == pytest.approx(steady, rel=1e-3)
    # the linear law's steady speed: 1.5 tau_y + 3 eta u / h = rho g h sin -> 20 % slower here
    res = slope_run(1.0, "approximate", eta, 2.0, max_dt=0.02)
    speed, _ = interior(res.snapshots[-1], 15.0)
    assert speed.mean() == pytest.approx((t - 1.5 * TAU_Y) * hm / (3 * eta), rel=1e-3)
    assert speed.mean() < 0.85 * steady


@pytest.mark.parametrize("law,h0,moves", [("exact", 0.97 * H_STOP, False), ("exact", 1.04 * H_STOP, True),
                                          ("approximate", 1.4 * H_STOP, False)])
def test_layer_flows_only_above_the_stopping_thickness(law, h0, moves):
    """Exact law: the interior rests exactly below h_stop and flows above it. The linear law
    yields at 1.5 tau_y, so it holds layers up to 1.5 h_stop."""
    res = slope_run(h0, law, 3000.0, 2.0)
    for snap in res.snapshots[1:]:
        speed, h = interior(snap, 15.0)
        if law == "exact":
            assert (h.min() > H_STOP) if moves else (h.max() < H_STOP)
        assert (speed.min() > 0.0) if moves else (speed.max() == 0.0)


def test_spreading_flow_comes_to_rest_at_the_stopping_thickness():
    """An 8 m long, 1 m thick release (2 h_stop) slumps down the 20 deg slope and thins until it
    rests (kinetic energy 1e-4 of its peak); its deposit is h_stop thick. With the linear law
    it rests near 1.5 h_stop instead."""
    thick = {}
    for law in ("exact", "approximate"):
        res = slope_run(2 * H_STOP, law, 300.0, 60.0, release_length=8.0, width=20.0, ke_ratio=1e-4)
        assert res.info.stop_reason == "at rest"
        snap = res.snapshots[-1]
        h = snap["depth"][np.abs(snap["y"]) < 4.0] * COS
        thick[law] = np.percentile(h, 90) / H_STOP
    assert thick["exact"] == pytest.approx(1.0, abs=0.08)
    assert thick["approximate"] > 1.3
