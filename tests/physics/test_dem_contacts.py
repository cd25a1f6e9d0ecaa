"""DEM contact law against its closed forms: restitution, contact time, energy, input errors."""

import math

import numpy as np
import pytest

from dfpipe.dem import Simulation, make_law, periodic_box, plane
from dfpipe.dem import contact
from dfpipe.errors import InputError, SolverError

A = 0.01  # m
RHO = 2650.0
MASS = 4.0 / 3.0 * math.pi * A**3 * RHO
KN = 2.0e4


def head_on(e, speed=0.5, gap=1e-4, mu=0.0, kn=KN):
    """Two equal spheres approaching along x; returns (measured e, measured t_c, closed-form t_c, dt)."""
    law = make_law(kn, e, mu)
    x = np.array([[0.0, 0.0, 0.0], [2 * A + gap, 0.0, 0.0]])
    v = np.array([[speed, 0.0, 0.0], [-speed, 0.0, 0.0]])
    sim = Simulation(x, A, RHO, law, v=v, gravity=(0.0, 0.0, 0.0))
    times, overlaps = [0.0], [2 * A - (sim.x[1, 0] - sim.x[0, 0])]
    while True:
        sim.run(1)
        times.append(sim.time)
        overlaps.append(2 * A - (sim.x[1, 0] - sim.x[0, 0]))
        if overlaps[-2] > 0 >= overlaps[-1] or sim.steps > 100000:
            break
    d = np.array(overlaps)
    tt = np.array(times)
    k0 = int(np.argmax(d > 0))  # first step in contact
    k1 = len(d) - 1  # first step out
    t_in = tt[k0 - 1] + (tt[k0] - tt[k0 - 1]) * (-d[k0 - 1]) / (d[k0] - d[k0 - 1])
    t_out = tt[k1 - 1] + (tt[k1] - tt[k1 - 1]) * d[k1 - 1] / (d[k1 - 1] - d[k1])
    sim.run(5)  # clear of the contact
    e_meas = (sim.v[1, 0] - sim.v[0, 0]) / (2 * speed)
    tc = contact.contact_time(kn, MASS / 2, law.zn)
    return e_meas, t_out - t_in, tc, sim.dt


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_binary_collision_restitution_and_contact_time(e):
    e_meas, tc_meas, tc, dt = head_on(e)
    assert dt == pytest.approx(tc / 50)
    assert e_meas == pytest.approx(e, rel=5e-3)  # measured: 0.3 % (e 0.1) and better
    assert tc_meas == pytest.approx(tc, rel=5e-3)


def test_closed_forms_round_trip():
    for e in (1e-3, 0.1, 0.5, 0.9, 1.0):
        assert contact.restitution(contact.damping_ratio(e)) == pytest.approx(e, rel=1e-12, abs=1e-15)
    # e -> 0: damping capped, contact time and time step finite
    z = contact.damping_ratio(1e-300)
    assert z == contact.ZETA_MAX
    assert math.isfinite(contact.contact_time(KN, MASS / 2, z))


def test_vanishing_restitution_stays_finite():
    e_meas, tc_meas, tc, dt = head_on(1e-12)
    assert math.isfinite(e_meas) and math.isfinite(tc_meas)
    assert abs(e_meas) < 1e-3
    assert contact.check_time_step(dt, make_law(KN, 1e-12, 0.5), MASS) is None


def test_oblique_collision_without_friction_leaves_spin_zero():
    law = make_law(KN, 0.7, 0.0)
    x = np.array([[0.0, 0.0, 0.0], [2 * A + 1e-4, 0.8 * A, 0.0]])
    v = np.array([[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]])
    sim = Simulation(x, A, RHO, law, v=v, gravity=(0, 0, 0))
    sim.run(400)
    assert np.all(sim.w == 0.0)
    # with friction the same collision spins both spheres the same way (equal and opposite
    # tangential forces at opposite contact offsets)
    sim = Simulation(x, A, RHO, make_law(KN, 0.7, 0.5), v=v, gravity=(0, 0, 0))
    sim.run(400)
    assert abs(sim.w[0, 2]) > 1.0
    assert sim.w[0, 2] == pytest.approx(sim.w[1, 2], rel=1e-9)
    assert np.allclose(sim.v.sum(axis=0), 0.0, atol=1e-12)  # momentum


def test_energy_conserved_without_damping_or_friction():
    """30 spheres bouncing in a periodic (x, z) box on a floor under gravity, e = 1, mu = 0."""
    rng = np.random.default_rng(1)
    law = make_law(KN, 1.0, 0.0)
    g = np.array([0.0, -9.81, 0.0])
    pts = []
    while len(pts) < 30:
        p = rng.uniform([0, A, 0], [0.08, 0.15, 0.08])
        if all(np.linalg.norm((p - q) - np.array([0.08, 0, 0.08]) * np.round((p - q) / 0.08) * [1, 0, 1]) > 2.2 * A
               for q in pts):
            pts.append(p)
    v = rng.normal(0.0, 0.3, (30, 3))
    sim = Simulation(np.array(pts), A, RHO, law, box=periodic_box(lx=0.08, lz=0.08), walls=[plane((0, 0, 0), (0, 1, 0))],
                     gravity=g, v=v)

    def total():
        en = sim.energies()
        return en["kinetic"] + en["rotational"] + en["gravity"] + en["elastic"]

    e0 = total()
    sim.run(20000)  # 0.68 s, ~16 contacts per particle
    scale = sim.energies()["kinetic"] + sim.energies()["gravity"] - sim.mass.sum() * 9.81 * A
    assert sim.contact_count >= 0
    assert abs(total() - e0) / e0 < 2e-3  # measured 2e-5 (the drift is bounded by the step's error)
    assert scale > 0


def test_input_errors():
    law = make_law(KN, 0.5, 0.5)
    for bad in (0.0, -0.1, 1.5, float("nan")):
        with pytest.raises(InputError, match="restitution"):
            make_law(KN, bad, 0.5)
    with pytest.raises(InputError, match="stability bound"):
        Simulation([[0, 0, 0]], A, RHO, law, dt=1e-3)
    with pytest.raises(InputError, match="overlap"):
        Simulation([[0, 0, 0], [1.5 * A, 0, 0]], A, RHO, law)
    Simulation([[0, 0, 0], [1.99 * A, 0, 0]], A, RHO, law)  # within the 5 % tolerance
    with pytest.raises(InputError, match="non-finite"):
        Simulation([[0, float("nan"), 0]], A, RHO, law)
    with pytest.raises(InputError, match="periodic"):
        Simulation([[0, 0, 0]], A, RHO, law, box=periodic_box(lx=4 * A))
    sim = Simulation([[0, 0, 0]], A, RHO, law)
    sim.fext[0, 0] = np.inf  # a caller's force gone bad
    with pytest.raises(SolverError, match="non-finite"):
        sim.run(10)


def test_periodic_image_collision():
    """A sphere near x = L hits one near x = 0 through the periodic boundary."""
    law = make_law(KN, 1.0, 0.0)
    L = 0.1
    x = np.array([[L - A - 1e-4, 0.0, 0.0], [A, 0.0, 0.0]])
    v = np.array([[0.5, 0.0, 0.0], [0.0, 0.0, 0.0]])
    sim = Simulation(x, A, RHO, law, box=periodic_box(lx=L), v=v, gravity=(0, 0, 0))
    sim.run(300)
    assert sim.v[0, 0] == pytest.approx(0.0, abs=2e-3)
    assert sim.v[1, 0] == pytest.approx(0.5, rel=4e-3)


def test_external_force_hook_and_fixed_particles():
    """A caller's per-particle force (e.g. fluid drag) accelerates a free sphere at F/m; a fixed
    sphere neither moves nor spins whatever acts on it."""
    law = make_law(KN, 0.5, 0.5)
    sim = Simulation([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], A, RHO, law, gravity=(0, 0, 0), fixed=[False, True])
    sim.fext[:] = [1e-3, 0.0, 0.0]
    sim.text[:] = [0.0, 0.0, 1e-6]
    sim.run(1000)
    assert sim.v[0, 0] == pytest.approx(1e-3 / MASS * sim.time, rel=1e-9)
    assert sim.w[0, 2] == pytest.approx(1e-6 / (0.4 * MASS * A * A) * sim.time, rel=1e-9)
    assert np.all(sim.v[1] == 0.0) and np.all(sim.w[1] == 0.0) and sim.x[1, 0] == 0.1
