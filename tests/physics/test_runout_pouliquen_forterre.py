"""Pouliquen & Forterre (2002) granular basal friction of the runout (friction.model:
pouliquen_forterre) against its analytic consequences for a uniform layer on a slope theta.

Uniform layer, no pressure gradient: du/dt = g sin(theta) - g cos(theta) mu(h, Fr), Fr = u / sqrt(g h
cos theta). On the dynamic branch mu(h, Fr) = tan(theta) gives (h_stop(theta) = L (mu2 - tan theta) /
(tan theta - mu1))

    Fr_steady = beta h / h_stop(theta) - Gamma,

stable (mu grows with Fr: a slower layer accelerates to it, a faster one decelerates). A layer
thinner than h_stop has mu(h, Fr) > tan(theta) at every Fr > 0, so it decelerates and stops; a
layer at rest starts only where tan(theta) > mu_start(h), i.e. h > h_start(theta) =
L ((mu2 - mu1) / (tan theta - mu3) - 1) (hysteresis: between h_stop and h_start it stays at rest,
and flows steadily if set moving)."""

import math

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

from dfpipe.analytic import granular as an
from dfpipe.runout import bed, laws, params, physics
from dfpipe.runout.cases import inclined_plane
from dfpipe.runout.simulate import simulate
from dfpipe.scene import validate

RHO, G, THETA = 2000.0, 9.81, 25.0
SIN, COS, TAN = (f(math.radians(THETA)) for f in (math.sin, math.cos, math.tan))
MU1, MU2, MU3 = math.tan(math.radians(20.0)), math.tan(math.radians(32.0)), math.tan(math.radians(21.5))
H_STOP, BETA = 0.5, 0.136
ELL = H_STOP * (TAN - MU1) / (MU2 - TAN)  # h_stop(25 deg) = 0.5 m
H_START = ELL * ((MU2 - MU1) / (TAN - MU3) - 1.0)  # 0.84 m


def mu(h, fr, gamma=0.0, ex=1e-3):
    """The law written out (Pouliquen & Forterre 2002, offset of Forterre & Pouliquen 2003)."""
    dyn = lambda f: MU1 + (MU2 - MU1) / (BETA * h / (ELL * (f + gamma)) + 1.0)  # noqa: E731
    start = MU3 + (MU2 - MU1) / (h / ELL + 1.0)
    return dyn(fr) if fr >= BETA else (fr / BETA) ** ex * (dyn(BETA) - start) + start


def law(gamma=0.0):
    return physics.BasalLaw(laws.POULIQUEN_FORTERRE, MU1, MU2, RHO, G, 1e-4,
                            MU3, BETA, ELL, gamma, 1e-3)


def march(h, s0, t_end, dt, gamma=0.0):
    """The runout's kick alone on a uniform slope (no pressure force): speeds at every step."""
    n = len(s0)
    s0 = np.asarray(s0, float)
    ux, uy, uz = s0 * COS, np.zeros(n), -s0 * SIN  # along the bed, down the slope
    zero = np.zeros(n)
    bed_at = bed.BedSample(zero, np.full(n, -TAN), zero, np.full(n, COS), np.full(n, G * COS), np.zeros(n, np.int64))
    hh = np.full(n, h)
    out = [s0.copy()]
    lw = law(gamma)
    for _ in range(int(round(t_end / dt))):
        physics.kick(ux, uy, uz, zero, zero, bed_at, hh, n, dt, lw, np.ones(n))
        out.append(np.sqrt(ux * ux + uy * uy + uz * uz))
    return np.array(out)


def ode(h, s0, t_end, gamma=0.0):
    c = math.sqrt(G * COS * h)
    return solve_ivp(lambda t, u: [G * SIN - G * COS * mu(h, max(u[0], 1e-300) / c, gamma)], (0.0, t_end), [s0],
                     dense_output=True, rtol=1e-10, atol=1e-12, max_step=0.05)


def test_parameters_of_the_case():
    assert an.h_stop(THETA, MU1, MU2, ELL) == pytest.approx(H_STOP, rel=1e-12)
    assert H_STOP < 0.7 < H_START < 1.0


@pytest.mark.parametrize("gamma", [0.0, 0.1])
def test_uniform_layer_relaxes_to_the_steady_froude_number(gamma):
    """h = 1 m = 2 h_stop: from rest (h > h_start: it starts), from below and from above the steady
    speed, the kick follows the ODE (backward Euler, dt = 5 ms: within 0.2 % of the steady speed,
    measured 0.014-0.050 %) and ends at
    Fr = beta h / h_stop - Gamma (within 1e-5 after 20 s = 13 relaxation times; a layer started
    at the steady speed keeps it to 1e-12: the step's fixed point is mu = tan theta exactly)."""
    h = 1.0
    fr_ss = an.pf_steady_froude(THETA, h, MU1, MU2, ELL, BETA, gamma)
    c = math.sqrt(G * COS * h)
    u_ss = fr_ss * c
    s0 = [0.0, 0.5 * u_ss, 2.0 * u_ss]
    dt, t_end = 0.005, 20.0
    speeds = march(h, s0, t_end, dt, gamma)
    t = np.arange(speeds.shape[0]) * dt
    for j, s in enumerate(s0):
        ref = ode(h, s, t_end, gamma).sol(t)[0]
        assert np.max(np.abs(speeds[:, j] - ref)) < 0.002 * u_ss
        d = np.diff(speeds[:, j])
        assert np.all(d >= -1e-12) if s < u_ss else np.all(d <= 1e-12)  # accelerates / decelerates monotonically
        assert speeds[-1, j] / c == pytest.approx(fr_ss, rel=1e-5)
    kept = march(h, [u_ss], 2.0, dt, gamma)[:, 0]
    assert np.allclose(kept, u_ss, rtol=1e-12)


def test_layer_thinner_than_h_stop_stops():
    """h = 0.8 h_stop moving at 1 m/s (Fr 0.5) decelerates and comes to rest in finite time, as the
    ODE says (measured 3.575 s against 3.577 s), then stays at rest."""
    h = 0.8 * H_STOP
    speeds = march(h, [1.0], 5.0, 0.005)[:, 0]
    assert np.all(np.diff(speeds) <= 0.0)
    stop = int(np.argmax(speeds == 0.0))
    assert stop > 0 and np.all(speeds[stop:] == 0.0)
    # stopping time from the ODE: the first time its speed reaches 0
    sol = ode(h, 1.0, 5.0)
    tt = np.linspace(0, 5, 50001)
    t_ode = tt[np.argmax(sol.sol(tt)[0] <= 0.0)]
    assert stop * 0.005 == pytest.approx(t_ode, abs=0.03)
    for h_thin in (0.3 * H_STOP, 0.9 * H_STOP):
        s = march(h_thin, [2.0], 20.0, 0.01)[:, 0]
        assert s[-1] == 0.0


def test_hysteresis_between_h_stop_and_h_start():
    """h = 0.7 m (h_stop < h < h_start): at rest it stays at rest; set moving it flows at the
    steady Fr = beta h / h_stop. h = 1 m > h_start starts from rest."""
    s = march(0.7, [0.0, 1.0], 15.0, 0.005)
    assert np.all(s[:, 0] == 0.0)
    assert s[-1, 1] / math.sqrt(G * COS * 0.7) == pytest.approx(BETA * 0.7 / H_STOP, rel=1e-6)
    assert march(1.0, [0.0], 0.1, 0.005)[-1, 0] > 0.0


def slope_run(h0, end, **friction):
    terrain = inclined_plane(THETA, 50.0, 30.0, 1.0, 30.0, h0)
    fr = {"model": "pouliquen_forterre", "pf_mu1": MU1, "pf_mu2": MU2, "pf_mu3": MU3, "pf_beta": BETA,
          "pf_length_m": ELL, **friction}
    runout = {"density": RHO, "particles": {"spacing": 0.5, "split_stretch_ratio": 0.0}, "friction": fr,
              "time": {"end_time": end, "output_interval": end / 4, "max_dt": 0.02},
              "stop_at_rest": {"enabled": False}}
    return simulate(terrain, {"name": "pf", "runout": validate(runout, "runout.schema.yaml", "test")}, snapshots=True)


def interior(snap, s_mid=15.0):
    sel = (np.abs(snap["x"] / COS - s_mid) < 4.0) & (np.abs(snap["y"]) < 4.0)
    speed = np.sqrt(snap["ux"] ** 2 + snap["uy"] ** 2 + snap["uz"] ** 2)
    return speed[sel], snap["depth"][sel] * COS


def test_runout_layer_follows_the_law_and_a_thin_layer_stays():
    """Full runout on a 25 deg plane: a 1 m layer's interior follows the ODE (0.5 %; measured
    +0.008 % at 0.5 s to -0.20 % at 2 s, max_dt 0.02 s); a 0.4 m layer (below h_stop) never moves."""
    res = slope_run(1.0, 2.0)
    _, h = interior(res.snapshots[0])
    hm = float(h.mean())
    sol = ode(hm, 0.0, 2.0)
    for snap in res.snapshots[1:]:
        speed, h = interior(snap)
        assert np.ptp(h) < 1e-4 * hm  # uniform: no pressure gradient inside
        assert speed.mean() == pytest.approx(sol.sol(snap["time"])[0], rel=0.005)
    res = slope_run(0.4, 1.0)
    for snap in res.snapshots[1:]:
        speed, _ = interior(snap)
        assert speed.max() == 0.0


def test_granular_from_reads_the_parameter_file(tmp_path):
    """The granular stage's file (format dfpipe-granular-friction) replaces the pf_* keys."""
    entries = {"mu1": MU1, "mu2": MU2, "mu3": MU3, "beta": BETA, "L": ELL / 5e-4, "d": 5e-4, "length": ELL,
               "froude_offset": 0.1, "exponent": 2e-3}
    doc = {"format": "dfpipe-granular-friction", "version": 1,
           "pouliquen_forterre": {k: {"value": v} for k, v in entries.items()}}
    path = tmp_path / "friction.yaml"
    path.write_text(yaml.safe_dump(doc))
    p = params.from_scene({"runout": {"friction": {"model": "pouliquen_forterre", "granular_from": str(path)}}})
    assert p.model == laws.POULIQUEN_FORTERRE and (p.p0, p.p1) == (MU1, MU2)
    assert p.extra == pytest.approx((MU3, BETA, ELL, 0.1, 2e-3), rel=1e-15)
    doc["pouliquen_forterre"]["mu2"]["value"] = 0.1
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(Exception) as exc:
        params.from_scene({"runout": {"friction": {"model": "pouliquen_forterre", "granular_from": str(path)}}})
    assert "pouliquen_forterre.mu2" in str(exc.value)


def test_scene_checks_the_friction_ordering():
    with pytest.raises(Exception) as exc:
        params.from_scene({"runout": {"friction": {"model": "pouliquen_forterre", "pf_mu1": 0.5, "pf_mu2": 0.4}}})
    assert "pf_mu2" in str(exc.value)


def test_serial_and_parallel_kicks_agree():
    """The law's branch in both builds of the kick (dfpipe.dispatch), speeds on both sides of beta."""
    from dfpipe import dispatch

    n = 200
    rng = np.random.default_rng(4)
    s0 = 10 ** rng.uniform(-3, 0.7, n)
    h = rng.uniform(0.2, 2.0, n)
    zero = np.zeros(n)
    bed_at = bed.BedSample(zero, np.full(n, -TAN), zero, np.full(n, COS), np.full(n, G * COS), np.zeros(n, np.int64))
    out = {}
    for build in ("serial", "parallel"):
        with dispatch.forced(build):
            dispatch.use_parallel(1, 1)
            ux, uy, uz = s0 * COS, np.zeros(n), -s0 * SIN
            physics.kick(ux, uy, uz, zero, zero, bed_at, h, n, 0.01, law(), np.ones(n))
            out[build] = np.sqrt(ux * ux + uy * uy + uz * uz)
    assert np.allclose(out["serial"], out["parallel"], rtol=1e-13, atol=0.0)
    # and each speed solves the backward-Euler step s = s* - dt g_n mu(h, s) (or stopped)
    s_star = s0 + 0.01 * G * SIN
    for s, ss, hh in zip(out["serial"], s_star, h):
        if s > 0:
            assert s == pytest.approx(ss - 0.01 * G * COS * mu(hh, s / math.sqrt(G * COS * hh)), rel=1e-12, abs=1e-14)
        else:
            assert ss <= 0.01 * G * COS * mu(hh, 0.0)
