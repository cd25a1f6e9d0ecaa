"""Reservoir MPS against independent references: hydrostatics, Poiseuille (Newtonian and
Bingham), Martin & Moyce dam break, and extreme reservoir cases."""

import numpy as np
import pytest

from dfpipe.analytic.dam_break_data import MARTIN_MOYCE_T, martin_moyce_front
from dfpipe.analytic.poiseuille import (
    bingham_flux,
    bingham_plug_half_width,
    bingham_velocity,
    newtonian_flux,
    newtonian_velocity,
)
from dfpipe.errors import InputError
from dfpipe.reservoir.case import design_of, run_case
from dfpipe.reservoir.geometry import build_section
from dfpipe.reservoir.solver import MPS, Materials, Settings
from dfpipe.reservoir.walls import Walls
from dfpipe.scene import validate


pytestmark = pytest.mark.usefixtures("numba_one_thread")  # tests/physics/conftest.py


def column(nx, ny, l0):
    x, y = np.meshgrid((np.arange(nx) + 0.5) * l0, (np.arange(ny) + 0.5) * l0)
    return np.c_[x.ravel(), y.ravel()]


def test_hydrostatic_tank_pressure_wall_force_and_no_leakage():
    l0, width, depth, rho = 0.02, 0.4, 0.4, 1000.0
    pos = column(20, 20, l0)
    walls = Walls.from_polylines([([(0, 1.0), (0, 0), (width, 0)], 0), ([(width, 0), (width, 1.0)], 1)])
    # a viscous liquid settles fast; hydrostatics does not depend on viscosity
    mat = Materials(np.array([rho, rho]), np.array([10.0, 10.0]), np.zeros(2))
    m = MPS(Settings(l0=l0, dt_max=5e-4), mat, walls, pos, np.zeros_like(pos), np.zeros(len(pos), int), load_group=1)
    forces = []
    while m.time < 1.0:
        m.step()
        if m.time > 0.5:
            forces.append(m.load.sum(0)[0])
    y = m.pos[:, 1]
    deep = y < y.max() - 0.05
    slope = np.polyfit(y[deep], m.p[deep], 1)[0]
    assert slope == pytest.approx(-rho * 9.81, rel=0.03)
    ref = rho * 9.81 * depth**2 / 2  # wall force per unit width
    assert np.mean(forces) == pytest.approx(ref, rel=0.03)
    assert np.all((m.pos[:, 0] > 0) & (m.pos[:, 0] < width) & (m.pos[:, 1] > 0))
    assert np.sqrt((m.vel**2).sum(1).mean()) < 0.01


def channel(l0, h, tau, eta, acc, dt):
    lx = 10 * l0
    pos = column(10, int(round(2 * h / l0)), l0)
    walls = Walls.from_polylines([([(-1, 0), (lx + 1, 0)], 0), ([(lx + 1, 2 * h), (-1, 2 * h)], 0)])
    mat = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, eta]), np.array([0.0, tau]))
    s = Settings(l0=l0, dt_max=dt, gravity=(acc, 0.0), period=lx, regularisation=100.0)
    return MPS(s, mat, walls, pos, np.zeros_like(pos), np.ones(len(pos), int)), lx


def test_newtonian_poiseuille_profile_and_flux():
    l0, h, eta, acc = 0.005, 0.05, 10.0, 10.0
    m, lx = channel(l0, h, 0.0, eta, acc, 1e-3)
    m.run_until(1.0)  # > 10 viscous times (2h)^2/(pi^2 nu)
    y, u = m.pos[:, 1], m.vel[:, 0]
    ue = newtonian_velocity(y, h, acc, eta / 1000.0)
    assert np.abs(u - ue).max() < 0.03 * ue.max()
    assert u.sum() * l0 * l0 / lx == pytest.approx(newtonian_flux(h, acc, eta / 1000.0), rel=0.03)
    assert np.abs(m.vel[:, 1]).max() < 0.01 * ue.max()


def test_wall_shear_load_balances_the_driving_force_in_poiseuille_flow():
    """Steady channel flow: each wall carries half the body force, rho a h per unit length
    (momentum balance), all of it as shear: the pressure is uniform (no gravity across)."""
    l0, h, eta, acc, rho = 0.005, 0.05, 10.0, 10.0, 1000.0
    lx = 10 * l0
    walls = Walls.from_polylines([([(-1, 0), (lx + 1, 0)], 0), ([(lx + 1, 2 * h), (-1, 2 * h)], 1)])
    mat = Materials(np.array([rho, rho]), np.array([1e-3, eta]), np.zeros(2))
    pos = column(10, int(round(2 * h / l0)), l0)
    m = MPS(Settings(l0=l0, dt_max=1e-3, gravity=(acc, 0.0), period=lx), mat, walls, pos, np.zeros_like(pos),
            np.ones(len(pos), int), load_group=0)
    m.run_until(1.0)
    fx, fy = m.load.sum(0)
    assert fx == pytest.approx(rho * acc * h * lx, rel=0.03)
    assert abs(fy) < 0.03 * fx


def test_bingham_poiseuille_profile_plug_and_flux():
    l0, h, tau, eta, acc, rho = 0.005, 0.05, 150.0, 10.0, 10.0, 1000.0
    m, lx = channel(l0, h, tau, eta, acc, 1e-3)
    m.run_until(0.8)
    y, u = m.pos[:, 1], m.vel[:, 0]
    ue = bingham_velocity(y, h, rho, acc, tau, eta)
    assert np.abs(u - ue).max() < 0.03 * ue.max()
    assert u.sum() * l0 * l0 / lx == pytest.approx(bingham_flux(h, rho, acc, tau, eta), rel=0.03)
    # plug: where the profile is within 0.5 % of its maximum; analytic half-width y0 = tau/(rho a)
    y0 = bingham_plug_half_width(h, rho, acc, tau)
    plug = np.abs(y[u > 0.995 * u.max()] - h).max()
    plug_ref = np.abs(y[ue > 0.995 * ue.max()] - h).max()
    assert plug == pytest.approx(plug_ref, abs=1.01 * l0)
    assert plug_ref >= y0 - l0


def test_dam_break_front_against_martin_moyce():
    l0, a = 0.01, 0.1
    pos = column(10, 20, l0)
    walls = Walls.from_polylines([([(0, 0.6), (0, 0), (0.6, 0), (0.6, 0.6)], 0)])
    mat = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, 1e-3]), np.zeros(2))
    m = MPS(Settings(l0=l0, dt_max=1e-3, courant=0.2), mat, walls, pos, np.zeros_like(pos), np.zeros(len(pos), int))
    errors = []
    for T in MARTIN_MOYCE_T[MARTIN_MOYCE_T > 0.8]:
        m.run_until(T / np.sqrt(2 * 9.81 / a))
        errors.append(m.pos[:, 0].max() / a / martin_moyce_front(T) - 1)
    errors = np.array(errors)
    # MPS fronts run ahead of the experiment (no gate, no wall friction); measured ~+10 %
    assert np.all(np.abs(errors) < 0.2)
    assert np.abs(errors).mean() < 0.15


def reservoir_block(**numerics):
    return validate({"numerics": {"end_time": 0.4, "output_interval": 0.05, "snapshot_interval": 0.2, **numerics}},
                    "reservoir.schema.yaml", "scene.yaml")


@pytest.mark.parametrize("level", [0.0, 0.3])
def test_empty_and_full_reservoir_stay_finite(level):
    b = reservoir_block()
    ds = run_case(b, design_of(b, water_level=level))
    for k in ("capture_rate", "capture_rate_debris", "peak_horizontal_load", "inflow_volume"):
        assert np.isfinite(float(ds[k]))
    assert float(ds["inflow_volume"]) > 0
    if level == 0.0:
        assert float(ds["overflow_volume_water"]) == 0.0
    assert 0.0 <= float(ds["capture_rate_debris"]) <= 1.0


def test_zero_yield_stress_flows_and_huge_yield_stress_stops_on_the_slope():
    b = reservoir_block()
    sec = build_section(b["geometry"], b["slope_deg"])
    start = run_case(b, design_of(b, tau_b=0.0, eta_b=0.01), file="s.yaml")
    assert float(start["debris_front_x"][-1]) > float(start["debris_front_x"][0]) + 0.3
    # rho g H sin(theta) = 1495 * 9.81 * 0.2 * 0.17 = 510 Pa << tau_B: the block must not flow
    stuck = run_case(b, design_of(b, tau_b=5000.0, eta_b=10.0))
    front = stuck["debris_front_x"].values
    assert front[-1] < sec.slope_toe_x
    assert front[-1] - front[0] < 0.5 * b["numerics"]["l0"]


def test_denser_than_allowed_debris_is_an_input_error():
    b = validate({"debris": {"density": 3000.0}}, "reservoir.schema.yaml", "scene.yaml")
    with pytest.raises(InputError, match="debris density"):
        run_case(b, design_of(b), file="scene.yaml")


def test_inflow_source_injects_the_hydrograph_volume():
    from dfpipe.reservoir.inflow import froude_scaled

    b = validate({"inlet_gauge": "inlet", "source": {"type": "inflow", "length_scale": 20.0},
                  "numerics": {"end_time": 0.5}}, "reservoir.schema.yaml", "scene.yaml")
    t = np.linspace(0, 20, 41)
    hydro = froude_scaled(t, np.full(41, 4.0), np.ones(41), np.full(41, 4.0), 20.0)
    ds = run_case(b, design_of(b), hydro)
    expected = 4.0 / 20.0**1.5 * 0.5  # q_model * t_end
    l0 = b["numerics"]["l0"]
    assert float(ds["inflow_volume"]) == pytest.approx(expected, abs=2 * l0 * l0)
    assert np.isfinite(float(ds["capture_rate"]))
