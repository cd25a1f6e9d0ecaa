"""Coupling of the DEM engine with the SMAC fluid: exact sphere-cell volumes, single-sphere
settling against the Dallavalle / Di Felice terminal velocity, fluidised fixed arrays against
Richardson-Zaki, a fixed random packed bed against Ergun, zero-sum momentum exchange, bad input."""

import math

import numpy as np
import pytest

from dfpipe.dem import Simulation, make_law, periodic_box, plane
from dfpipe.errors import InputError
from dfpipe.sediment import coupling as C
from dfpipe.sediment.smac import Fluid, Grid
from dfpipe.sediment.transport import Case, make_bed

RS, RF, NU, D, G = 2500.0, 1000.0, 1e-6, 0.002, 9.81
SOFT = make_law(kn=1.0, e=0.5, mu=0.5)  # no contacts in these tests; soft spring allows dt = 1e-4..1e-3


def test_sphere_cell_volumes_exact_and_conserved():
    g = Grid(4, 5, 0.01, 0.0125, 0.01)
    rng = np.random.default_rng(0)
    n = 20
    x, y = rng.uniform(0, 0.01, n), rng.uniform(0.0005, 0.012, n)
    r = np.full(n, 0.001)
    cell = np.full((n, C.SLOTS), -1, dtype=np.int64)
    vol = np.zeros((n, C.SLOTS))
    solid = np.zeros((4, 5))
    C.sphere_cell_volumes(x, y, r, n, 4, 5, g.dx, g.dy, g.lx, C.GL_X, C.GL_W, cell, vol, solid)
    vp = 4 / 3 * math.pi * 1e-9
    assert abs(solid.sum() - n * vp) / (n * vp) < 1e-13  # measured 0 (telescoping + exact GL)
    # a sphere cut by one vertical plane only: the spherical cap is exact in closed form
    cell1 = np.full((1, C.SLOTS), -1, dtype=np.int64)
    vol1 = np.zeros((1, C.SLOTS))
    s1 = np.zeros((4, 5))
    h = 0.0004  # cap height past x = dx
    C.sphere_cell_volumes(np.array([g.dx - 0.001 + h]), np.array([0.006]), np.array([0.001]), 1, 4, 5, g.dx, g.dy,
                          g.lx, C.GL_X, C.GL_W, cell1, vol1, s1)
    cap = math.pi * h * h * (3 * 0.001 - h) / 3
    assert s1[1].sum() == pytest.approx(cap, rel=2e-3)  # measured 1.6e-3 (6-point GL over the cap's kink)


def test_single_sphere_terminal_velocity():
    g = Grid(2, 10, 0.02, 0.1, 0.01)
    fl = Fluid(g, nu=NU, rho=RF)
    dtc = 1e-3
    sim = Simulation([[0.005, 0.09, 0.005]], D / 2, RS, SOFT, box=periodic_box(lx=0.02, lz=0.01),
                     walls=[plane((0, 0, 0), (0, 1, 0))], gravity=(0, -G * (1 - RF / RS), 0), dt=dtc / 2)
    cp = C.Coupler(sim, fl, dtc)
    for _ in range(250):
        cp.step()
    uf, epsp, _ = cp.particle_fluid_state()
    w = -sim.v[0, 1]
    w_dv = C.dallavalle_terminal_velocity(D, RS, RF, NU)  # 0.2323 m/s, Re 465
    slip = w + uf[0, 1]
    # measured: w = 0.2314 (-0.4 %), slip vs the terminal velocity at the cell's eps: < 0.1 %
    assert w == pytest.approx(w_dv, rel=0.01)
    assert slip == pytest.approx(C.dallavalle_terminal_velocity(D, RS, RF, NU, eps=epsp[0]), rel=0.003)
    assert cp.last_exchange <= 1e-14 * cp.last_exchange_scale


@pytest.mark.parametrize("s, tol", [(2.2e-3, 0.06), (3.2e-3, 0.02)])
def test_fluidised_array_richardson_zaki(s, tol):
    """Fixed cubic array, fluid driven so that the fluid force on each sphere equals its submerged
    weight (g_f = (rho_s - rho_f) g (1 - eps) / rho_f): the superficial velocity is the hindered
    settling velocity U_t eps^n of Richardson & Zaki (1954)."""
    nx, ny, nz = 4, 12, 4
    xs = [((i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s) for i in range(nx) for j in range(ny) for k in range(nz)]
    g = Grid(nx, ny, nx * s, ny * s, nz * s)
    eps0 = 1 - math.pi * D**3 / 6 / s**3
    fl = Fluid(g, nu=NU, rho=RF, g_f=(RS - RF) * G * (1 - eps0) / RF)
    sim = Simulation(xs, D / 2, RS, SOFT, box=periodic_box(lx=nx * s, lz=nz * s), gravity=(0, -G * (1 - RF / RS), 0),
                     dt=1e-4, fixed=np.ones(len(xs), bool))
    cp = C.Coupler(sim, fl, 1e-4)
    ut = C.dallavalle_terminal_velocity(D, RS, RF, NU)
    n = C.richardson_zaki_n(ut * D / NU)  # 2.41
    fl.u[:] = ut * eps0 ** (n - 1)
    for _ in range(400):
        cp.step()
    U = eps0 * fl.mean_profile()[3:].mean()
    # measured U / (U_t eps^n): 0.961 at eps 0.607, 0.993 at eps 0.872
    assert U == pytest.approx(ut * eps0**n, rel=tol)
    # each sphere carries its submerged weight (drag + pressure-gradient force), measured within 1 %
    w_sub = (RS - RF) * G * math.pi * D**3 / 6
    assert sim.fext[:, 0].mean() == pytest.approx(w_sub, rel=0.015)


@pytest.fixture(scope="module")
def small_bed():
    case = Case(length=0.01, width=0.01, bed_depth=0.012, kn=100.0)
    return case, make_bed(case, settle_time=0.2)


def test_fixed_bed_ergun(small_bed):
    case, pos = small_bed
    H = 0.012
    pos = pos[pos[:, 1] + 0.001 <= H + 0.0003]
    g = Grid(4, 12, 0.01, H, 0.01)
    fl = Fluid(g, nu=NU, rho=RF, g_f=1.0)
    sim = Simulation(pos, D / 2, RS, SOFT, box=periodic_box(lx=0.01, lz=0.01), gravity=(0, 0, 0), dt=1e-4,
                     fixed=np.ones(len(pos), bool), overlap_tolerance=0.5)
    cp = C.Coupler(sim, fl, 1e-4)
    for _ in range(500):
        cp.step()
    rows = slice(2, 10)
    eb = fl.eps.mean(0)[rows].mean()
    ub = (fl.eps * fl.u).mean(0)[rows].mean()
    ratio = C.ergun_gradient(ub, eb, D, NU * RF, RF) / (RF * 1.0)
    # measured: eps 0.41, U 4.9 mm/s (Re 9.8); Ergun's gradient at that U is 1.15 x the imposed one
    assert 0.95 < ratio < 1.3
    assert cp.last_exchange <= 1e-12 * cp.last_exchange_scale


def test_bad_input():
    g = Grid(2, 10, 0.02, 0.1, 0.01)
    sim = Simulation([[0.005, 0.2, 0.005]], D / 2, RS, SOFT, box=periodic_box(lx=0.02, lz=0.01), dt=1e-3)
    with pytest.raises(InputError, match="outside the fluid grid"):
        C.Coupler(sim, Fluid(g), 1e-3)
    sim = Simulation([[0.005, 0.05, 0.005]], D / 2, RS, SOFT, box=periodic_box(lx=0.02, lz=0.01), dt=1e-3)
    with pytest.raises(InputError, match="whole number"):
        C.Coupler(sim, Fluid(g), 1.5e-3)
    with pytest.raises(InputError, match="model"):
        C.Coupler(sim, Fluid(g), 1e-3, model="C")
    with pytest.raises(InputError, match="fills"):
        Case(bed_depth=0.2).check()


@pytest.mark.parametrize("drive", [True, False])
def test_drive_on_particles_is_an_explicit_choice(drive):
    """A fixed sphere in fluid at rest under g_f: the streamwise force on it is the driving pressure
    gradient's rho_f V_p g_f when drive_on_particles, else zero (the abstract's eq. 1); buoyancy is
    the engine's reduced gravity and the pressure-gradient force of the (zero) dynamic pressure."""
    g = Grid(2, 10, 0.02, 0.1, 0.01)
    fl = Fluid(g, nu=NU, rho=RF, g_f=5.0)
    sim = Simulation([[0.005, 0.05, 0.005]], D / 2, RS, SOFT, box=periodic_box(lx=0.02, lz=0.01), dt=1e-4,
                     gravity=(0, -G * (1 - RF / RS), 0), fixed=[True])
    cp = C.Coupler(sim, fl, 1e-4, drive_on_particles=drive)
    cp.compute_forces()
    vp = math.pi * D**3 / 6
    assert sim.fext[0, 0] == pytest.approx(RF * vp * 5.0 if drive else 0.0, abs=1e-15)
    assert sim.gravity[1] * RS * vp == pytest.approx(-(RS - RF) * G * vp)


def test_no_drive_nothing_moves(small_bed):
    """g_f = 0 over a settled bed: the fluid stays at rest and the bed does not move (to the
    engine's residual settling)."""
    from dfpipe.sediment.transport import build
    case, pos = small_bed
    case = Case(length=0.01, width=0.01, bed_depth=0.012, kn=100.0, g_f=0.0, nx=4, ny=40, dt_c=1e-4)
    cp = build(case, pos)
    for _ in range(50):
        cp.step()
    # the bed settled under full gravity relaxes elastically under the buoyant one (pore flow
    # ~1 mm/s inside it); above it the fluid stays at rest and nothing is transported
    above = cp.fluid.grid.yc > 0.03  # 1.8 cm above the bed top: measured 1.3e-7 m/s
    assert np.abs(cp.fluid.u[:, above]).max() < 1e-6
    assert abs(cp.sim.v[:, 0].mean()) < 2e-3  # measured 4e-4 m/s (relaxation, no drive)
    assert np.abs(cp.sim.v).max() < 1e-2


def test_engine_step_beyond_its_bound_is_refused(small_bed):
    from dfpipe.sediment.transport import build
    _, pos = small_bed
    case = Case(length=0.01, width=0.01, bed_depth=0.012, kn=100.0, nx=4, ny=40, dem_dt_fraction=1.0)
    with pytest.raises(InputError, match="stability bound"):
        build(case, pos)
