"""A sphere on a plane: slip then no-slip rolling at (5/7) g sin(theta); rolling resistance
decelerating a rolling sphere at (5/7) mu_r g; a sphere held on a slope below tan(theta) = mu_r."""

import math

import numpy as np
import pytest

from dfpipe.dem import Simulation, make_law, plane

A = 0.01
RHO = 2650.0
G = 9.81
KN = 2.0e4


def sphere_on_plane(theta_deg, law, v0=0.0, w0=0.0):
    """Sphere resting on the plane y = 0, gravity tilted by theta towards +x; spin about -z rolls it to +x."""
    th = math.radians(theta_deg)
    g = (G * math.sin(th), -G * math.cos(th), 0.0)
    # start at the static overlap so no bounce
    m = 4.0 / 3.0 * math.pi * A**3 * RHO
    y0 = A - m * G * math.cos(th) / law.kn
    return Simulation([[0.0, y0, 0.0]], A, RHO, law, walls=[plane((0, 0, 0), (0, 1, 0))], gravity=g,
                      v=[[v0, 0.0, 0.0]], w=[[0.0, 0.0, -w0]])


def track(sim, steps, every):
    t, u, spin = [], [], []
    for _ in range(steps // every):
        sim.run(every)
        t.append(sim.time)
        u.append(sim.v[0, 0])
        spin.append(-sim.w[0, 2] * A)
    return np.array(t), np.array(u), np.array(spin)


def test_sliding_sphere_goes_over_to_rolling_at_five_sevenths_g_sin_theta():
    theta, mu = 20.0, 0.3  # rolls without slip once mu > (2/7) tan(theta) = 0.104
    sim = sphere_on_plane(theta, make_law(KN, 0.5, mu), v0=1.0)
    t, u, spin = track(sim, 12000, 100)  # 0.41 s
    th = math.radians(theta)
    # slip phase: a = g (sin - mu cos), slip ends at t* = v0 / (mu g cos (7/2))
    t_star = 1.0 / (3.5 * mu * G * math.cos(th))
    late = t > 1.5 * t_star + 0.02  # after the stick transient of the tangential spring (~0.01 s)
    assert np.max(np.abs(u[late] - spin[late])) < 2e-3  # no slip
    acc = np.polyfit(t[late], u[late], 1)[0]
    assert acc == pytest.approx(5.0 / 7.0 * G * math.sin(th), rel=5e-3)
    early = t < 0.8 * t_star
    acc_slip = np.polyfit(t[early], u[early], 1)[0]
    assert acc_slip == pytest.approx(G * (math.sin(th) - mu * math.cos(th)), rel=1e-2)


def test_rolling_resistance_decelerates_at_five_sevenths_mu_r_g():
    mu_r = 0.05
    sim = sphere_on_plane(0.0, make_law(KN, 0.5, 0.5, mu_roll=mu_r), v0=0.5, w0=0.5 / A)
    t, u, spin = track(sim, 6000, 100)
    acc = np.polyfit(t[5:], u[5:], 1)[0]
    assert acc == pytest.approx(-5.0 / 7.0 * mu_r * G, rel=2e-2)
    # without resistance it keeps rolling
    sim = sphere_on_plane(0.0, make_law(KN, 0.5, 0.5), v0=0.5, w0=0.5 / A)
    sim.run(3000)
    assert sim.v[0, 0] == pytest.approx(0.5, rel=1e-4)


@pytest.mark.parametrize("theta, moves", [(2.0, False), (4.0, True)])
def test_rolling_resistance_holds_a_sphere_below_its_repose_slope(theta, moves):
    """tan(theta) < mu_r: the limit torque mu_r a N holds it (tan 2 deg = 0.035, tan 4 deg = 0.070)."""
    sim = sphere_on_plane(theta, make_law(KN, 0.5, 0.5, mu_roll=0.05))
    sim.run(6000)
    speed = abs(sim.v[0, 0])
    if moves:
        assert speed > 0.02
    else:
        assert speed < 1e-4
