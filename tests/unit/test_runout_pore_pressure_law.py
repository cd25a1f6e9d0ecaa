"""The evolving pore-pressure law on its own (dfpipe.runout.pore_pressure): the exact step against
the exponential, against an independent 1-D consolidation solve, the dilatancy source against its
closed form, the bounds on stiff input, the mixing of entrained material, and the scene checks."""

import math

import numpy as np
import pytest

from dfpipe.errors import InputError
from dfpipe.runout import params, pore_pressure
from dfpipe.runout.pore_pressure import PoreLaw, step_ratio

H_MIN = 1e-4


def march(lam, t_end, steps, h, s, law):
    dt = t_end / steps
    for _ in range(steps):
        lam = step_ratio(lam, dt, h, s, law)
    return lam


@pytest.mark.parametrize("steps", [1, 7, 1000])
def test_relaxation_is_the_exact_exponential_at_any_step(steps):
    law = PoreLaw(2e-3, 0.5, 0.0, H_MIN)
    h, lam0, t = 0.3, 0.95, 4.0
    rate = math.pi ** 2 * 2e-3 / (4 * h * h)
    exact = 0.5 + (lam0 - 0.5) * math.exp(-rate * t)
    assert march(lam0, t, steps, h, 0.0, law) == pytest.approx(exact, rel=1e-12, abs=1e-14)


def consolidation_basal_excess(h, D, t_end, nz=200, steps=4000):
    """Basal excess pore pressure of 1-D diffusion dp/dt = D d2p/dz2 on [0, h], no flux at the bed
    (z = 0), p = 0 at the surface, from the leading-mode profile cos(pi z / (2 h)): Crank-Nicolson
    on a cell-centred grid (an independent reference for the law's rate)."""
    dz = h / nz
    z = (np.arange(nz) + 0.5) * dz
    p = np.cos(0.5 * math.pi * z / h)
    lap = np.zeros((nz, nz))
    for i in range(nz):
        lap[i, i] = -2.0
        if i > 0:
            lap[i, i - 1] = 1.0
        if i < nz - 1:
            lap[i, i + 1] = 1.0
    lap[0, 0] = -1.0  # no flux through the bed
    lap[-1, -1] = -3.0  # p = 0 on the surface, half a cell above the last centre
    lap *= D / dz ** 2
    dt = t_end / steps
    eye = np.eye(nz)
    step = np.linalg.solve(eye - 0.5 * dt * lap, eye + 0.5 * dt * lap)
    for _ in range(steps):
        p = step @ p
    # the bed value from the two lowest centres (no-flux: quadratic through the symmetric ghost)
    return (9.0 * p[0] - p[1]) / 8.0 / ((9.0 * math.cos(0.5 * math.pi * z[0] / h)
                                          - math.cos(0.5 * math.pi * z[1] / h)) / 8.0)


def test_relaxation_rate_is_that_of_1d_consolidation():
    """From the slowest diffusion mode the basal excess decays as exp(-pi^2 D t / (4 h^2)): the law
    matches a finite-difference diffusion solve of the layer to its discretisation error."""
    h, D, t = 0.2, 1e-3, 8.0  # 1.23 e-folds
    ref = consolidation_basal_excess(h, D, t)
    law = PoreLaw(D, 0.0, 0.0, H_MIN)
    assert step_ratio(1.0, t, h, 0.0, law) == pytest.approx(ref, rel=1e-5)  # measured 2.5e-6 (200 cells)


def test_uniform_excess_diffusion_series_tends_to_the_leading_mode():
    """For an initially uniform excess the basal value of the 1-D diffusion series is
    4/pi sum (-1)^n/(2n+1) exp(-(2n+1)^2 t / tau), tau = 4 h^2 / (pi^2 D): after a time tau it is the
    law's exponential times the leading amplitude 4/pi (1.27); early, the law overestimates the
    drainage time of an initially uniform excess (documented in docs/runout.md)."""
    h, D = 0.2, 1e-3
    law = PoreLaw(D, 0.0, 0.0, H_MIN)
    tau = 4 * h * h / (math.pi ** 2 * D)
    n = np.arange(400)

    def series(t):
        return 4 / math.pi * np.sum((-1.0) ** n / (2 * n + 1) * np.exp(-(2 * n + 1) ** 2 * t / tau))

    assert series(1e-4 * tau) == pytest.approx(1.0, abs=0.02)
    assert series(3 * tau) == pytest.approx(4 / math.pi * step_ratio(1.0, 3 * tau, h, 0.0, law), rel=1e-9)
    assert series(0.5 * tau) == pytest.approx(0.7675, abs=1e-3)
    assert step_ratio(1.0, 0.5 * tau, h, 0.0, law) == pytest.approx(math.exp(-0.5), rel=1e-12)


@pytest.mark.parametrize("c", [0.02, -0.05])
def test_dilatancy_source_against_its_closed_form(c):
    """d(lambda)/dt = -r (lambda - lambda_h) - c (1 - lambda) s / h with s, h fixed: linear with
    a = r - c s / h, b = r lambda_h - c s / h, lambda(t) = b / a + (lambda0 - b / a) e^(-a t)."""
    D, lh, h, s, lam0, t = 1e-3, 0.5, 0.25, 4.0, 0.7, 0.4
    law = PoreLaw(D, lh, c, H_MIN)
    r = math.pi ** 2 * D / (4 * h * h)
    a, b = r - c * s / h, r * lh - c * s / h
    exact = b / a + (lam0 - b / a) * math.exp(-a * t)
    assert 0.0 < exact < 1.0
    assert march(lam0, t, 13, h, s, law) == pytest.approx(exact, rel=1e-11)
    # and a fine explicit (RK4) march of the ODE itself, independent of the closed form
    f = lambda y: -r * (y - lh) - c * (1 - y) * s / h  # noqa: E731
    y, dt = lam0, t / 4000
    for _ in range(4000):
        k1 = f(y)
        k2 = f(y + 0.5 * dt * k1)
        k3 = f(y + 0.5 * dt * k2)
        k4 = f(y + dt * k3)
        y += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6
    assert march(lam0, t, 1, h, s, law) == pytest.approx(y, rel=1e-10)


@pytest.mark.parametrize("D,c,h,s", [
    (1e-30, 0.0, 0.3, 1.0),  # D -> 0: lambda kept
    (1e30, 0.0, 0.3, 1.0),  # D huge: hydrostatic in one step
    (1e-3, 0.0, 1e-14, 0.0),  # h -> 0 (floored at h_min): hydrostatic
    (1e-3, 1e6, 1e-14, 50.0),  # violent dilation on a film: clamped at 0
    (1e-3, -1e6, 1e-14, 50.0),  # violent contraction on a film: liquefied, 1
    (1e-30, 1e3, 0.3, 30.0),  # dilation faster than any relaxation (growing exponent): clamped
    (1e-3, 0.5, 0.3, 1e-300),  # a dt ~ 0
])
@pytest.mark.parametrize("lam0", [0.0, 0.3, 1.0])
@pytest.mark.parametrize("dt", [1e-6, 0.05, 1e6])
def test_the_step_stays_in_the_unit_interval_on_stiff_input(D, c, h, s, lam0, dt):
    out = step_ratio(lam0, dt, h, s, PoreLaw(D, 0.5, c, H_MIN))
    assert math.isfinite(out) and 0.0 <= out <= 1.0
    if c == 0.0 and D >= 1e30 or (h < H_MIN and c == 0.0 and dt >= 0.05):
        assert out == pytest.approx(0.5, abs=1e-12)
    if D <= 1e-30 and c == 0.0:
        assert out == pytest.approx(lam0, abs=1e-20)
    if c >= 1e6 and dt >= 0.05:
        assert out == 0.0
    if c <= -1e6 and dt >= 0.05:  # the fixed point 1 - r (1 - lambda_h) / |a|: 2.5e-7 below liquefaction
        assert out == pytest.approx(1.0, abs=1e-6)


def test_entrained_material_mixes_by_mass():
    n = 3
    lam = np.array([0.9, 0.2, 0.6])
    v0 = np.array([1.0, 2.0, 0.5])
    v1 = np.array([1.5, 2.0, 2.5])
    pore_pressure.mix_entrained(lam, v0, v1, n, 0.3)
    assert np.allclose(lam, [(0.9 * 1.0 + 0.3 * 0.5) / 1.5, 0.2, (0.6 * 0.5 + 0.3 * 2.0) / 2.5], rtol=1e-14)


BED = {"areas": [{"name": "a", "box": [0, 0, 1, 1], "depth": 0.1}]}
EVOLVING = {"model": "evolving", "initial_ratio": 0.8, "hydraulic_diffusivity": 1e-3}


@pytest.mark.parametrize("block,extra,key", [
    ({**EVOLVING, "initial_ratio": 1.5}, {}, "runout.pore_pressure.initial_ratio"),
    ({**EVOLVING, "initial_ratio": -0.1}, {}, "runout.pore_pressure.initial_ratio"),
    ({**EVOLVING, "hydraulic_diffusivity": 0.0}, {}, "runout.pore_pressure.hydraulic_diffusivity"),
    ({**EVOLVING, "hydraulic_diffusivity": -1e-3}, {}, "runout.pore_pressure.hydraulic_diffusivity"),
    ({**EVOLVING, "hydraulic_diffusivity": math.inf}, {}, "runout.pore_pressure.hydraulic_diffusivity"),
    ({**EVOLVING, "hydraulic_diffusivity": math.nan}, {}, "runout.pore_pressure.hydraulic_diffusivity"),
    ({**EVOLVING, "dilatancy_coefficient": math.nan}, {}, "runout.pore_pressure.dilatancy_coefficient"),
    ({**EVOLVING, "entrained_ratio": 0.5}, {}, "runout.pore_pressure.entrained_ratio"),
    ({"entrained_ratio": 0.5}, {}, "runout.pore_pressure.entrained_ratio"),
    ({**EVOLVING, "entrained_ratio": 1.2}, {"erodible_bed": BED}, "runout.pore_pressure.entrained_ratio"),
    ({**EVOLVING, "fluid_density": 2500.0}, {}, "runout.pore_pressure.fluid_density"),
    (EVOLVING, {"friction": {"model": "bingham"}}, "runout.pore_pressure.model"),
    (EVOLVING, {"friction": {"pore_pressure_ratio": 0.5}}, "runout.friction.pore_pressure_ratio"),
])
def test_bad_pore_pressure_input_is_one_error_naming_the_key(block, extra, key):
    from dfpipe.scene import validate

    scene = {"name": "t", "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 1.0},
             "release": [{"box": [0, 0, 1, 1], "thickness": 0.5}],
             "runout": {"pore_pressure": block, **({"friction": extra["friction"]} if "friction" in extra else {})}}
    if "erodible_bed" in extra:
        scene["erodible_bed"] = extra["erodible_bed"]
    with pytest.raises(InputError) as err:
        params.from_scene(validate(scene, "scene.schema.yaml", "scene.yaml"))
    assert err.value.key == key, (err.value.key, err.value.message)


def test_a_good_block_fills_the_params():
    scene = {"runout": {"pore_pressure": {**EVOLVING, "dilatancy_coefficient": 0.1, "fluid_density": 1100.0}},
             "erodible_bed": {**BED, "pore_pressure_ratio": 0.4}}
    p = params.from_scene(scene)
    assert p.pp_evolving and p.pp_initial == 0.8 and p.pp_diffusivity == 1e-3 and p.pp_dilatancy == 0.1
    assert p.pp_fluid_density == 1100.0 and p.pp_entrained == 0.4
    p = params.from_scene({"runout": {"pore_pressure": {**EVOLVING, "entrained_ratio": 0.9}}, "erodible_bed": BED})
    assert p.pp_entrained == 0.9
    assert not params.from_scene({}).pp_evolving
