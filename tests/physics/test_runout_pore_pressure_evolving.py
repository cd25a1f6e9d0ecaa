"""Evolving basal pore pressure in the runout (runout.pore_pressure.model evolving): relaxation of a
resting layer against the exact exponential, a layer that the relaxing ratio brings to the edge of
motion (start time and speed against the analytic block), the volume budget and the pore-pressure
content sum(lambda V) with entrainment, the bounds on stiff input, and the gauge pore pressure."""

import math

import numpy as np
import pytest

from dfpipe.runout.cases import inclined_plane, pile_on_slope
from dfpipe.runout.simulate import simulate
from dfpipe.scene import validate

G = 9.81


def run(terrain, runout, snapshots=True, **scene):
    runout.setdefault("particles", {"spacing": 0.5})
    return simulate(terrain, {"name": "pp", "runout": validate(runout, "runout.schema.yaml", "test"), **scene},
                    snapshots=snapshots)


def speeds(snap):
    return np.sqrt(snap["ux"] ** 2 + snap["uy"] ** 2 + snap["uz"] ** 2)


def test_a_resting_layer_relaxes_as_the_exact_exponential():
    """A pile on 20 deg held by 35 deg friction at lambda <= 0.3 (effective 26 deg, steeper than bed and
    surface together, 24 deg): no particle moves, and each one's ratio is lambda_h + (lambda_0 - lambda_h)
    exp(-pi^2 D t / (4 h^2)) at its own thickness h (the dilatancy term is idle at rest)."""
    terrain = pile_on_slope(20.0, radius=10.0, h0=0.5, cell=0.5, size=30.0)
    lam0, lam_h, D, t_end = 0.3, 0.1, 2e-3, 4.0
    res = run(terrain, {"friction": {"friction_angle_deg": 35.0, "manning_n": 0.0},
                        "pore_pressure": {"model": "evolving", "initial_ratio": lam0, "hydraulic_diffusivity": D,
                                          "fluid_density": lam_h * 2000.0, "dilatancy_coefficient": 0.5},
                        "time": {"end_time": t_end, "output_interval": 2.0}, "stop_at_rest": {"enabled": False}})
    snap = res.snapshots[-1]
    assert speeds(snap).max() == 0.0 and snap["x"].size == res.snapshots[0]["x"].size
    h = np.maximum(snap["thickness"], 1e-4)
    exact = lam_h + (lam0 - lam_h) * np.exp(-math.pi ** 2 * D * t_end / (4 * h * h))
    err = np.abs(snap["pore_pressure_ratio"] - exact)
    assert err.max() < 1e-13, err.max()  # measured 6.7e-16
    assert np.ptp(exact) > 0.05  # the thin edge drains faster than the 0.5 m centre


THETA, DELTA = 20.0, 30.0


def test_relaxing_pore_pressure_brings_a_layer_to_the_edge_of_motion():
    """A wide 1 m layer on 20 deg with 30 deg friction starts dry (lambda 0) and its ratio rises to the
    hydrostatic 0.5: it is held until (1 - lambda) tan(delta) = tan(theta), at t* = -ln(1 - lambda_c /
    lambda_h) / r, then slides as the block du/dt = g (sin theta - (1 - lambda(t)) cos theta tan delta)."""
    D = 0.5
    terrain = inclined_plane(THETA, length=44.0, width=16.0, cell=0.5, release_length=24.0, h0=1.0)
    snaps = run(terrain, {"friction": {"friction_angle_deg": DELTA, "manning_n": 0.0},
                          "pore_pressure": {"model": "evolving", "initial_ratio": 0.0, "hydraulic_diffusivity": D},
                          "time": {"end_time": 1.8, "output_interval": 0.9}, "stop_at_rest": {"enabled": False}}
                ).snapshots
    th, de = math.radians(THETA), math.radians(DELTA)
    lam_c = 1.0 - math.tan(th) / math.tan(de)

    def centre(snap):
        s = snap["x"] / math.cos(th)
        mid = 0.5 * (s.min() + s.max())
        return (np.abs(snap["y"]) < 2.0) & (np.abs(s - mid) < 3.0)

    h = float(np.median(snaps[0]["thickness"][centre(snaps[0])]))
    r = math.pi ** 2 * D / (4 * h * h)
    t_star = -math.log(1.0 - lam_c / 0.5) / r
    assert 0.85 < t_star < 0.9 * 1.8
    at_09 = snaps[1]  # t = 0.9 s, before t*
    assert at_09["time"] < t_star
    assert speeds(at_09)[centre(at_09)].max() == 0.0
    lam = np.median(at_09["pore_pressure_ratio"][centre(at_09)])
    assert lam == pytest.approx(0.5 * (1 - math.exp(-r * 0.9)), rel=1e-9)
    # after t*: the analytic block speed (quadrature of the acceleration from t*)
    tt = np.linspace(t_star, 1.8, 20001)
    acc = G * (math.sin(th) - (1.0 - 0.5 * (1 - np.exp(-r * tt))) * math.cos(th) * math.tan(de))
    u_exact = float(np.trapezoid(acc, tt))
    end = snaps[2]
    u = float(np.median(speeds(end)[centre(end)]))
    assert u == pytest.approx(u_exact, rel=0.005), (u, u_exact)  # measured 1.5e-4 (Strang split; 4.4 % lagged)


def erodible_case(pore, end_time=2.0, bed_lambda=0.9):
    terrain = inclined_plane(30.0, length=50.0, width=20.0, cell=0.5, release_length=9.0, h0=0.5,
                             erodible=(9.0, 40.0, 0.1))
    # release 4 m wide from s = 3 m, away from the plane's sides and top: nothing leaves within end_time
    keep = (np.abs(terrain["y"]) < 2.0) & (terrain["x"] > 3.0 * math.cos(math.radians(30.0)))
    terrain["release_thickness"] = terrain["release_thickness"].where(keep, 0.0)
    bed = {"areas": [{"name": "a", "box": [0, 0, 1, 1], "depth": 0.1}], "friction_angle_deg": 15.0,
           "pore_pressure_ratio": bed_lambda, "density": 2000.0}
    return run(terrain, {"friction": {"friction_angle_deg": 10.0, "manning_n": 0.0}, "pore_pressure": pore,
                         "time": {"end_time": end_time, "output_interval": 0.5}, "stop_at_rest": {"enabled": False}},
               erodible_bed=bed)


def test_volume_budget_and_entrained_pore_pressure_content():
    """With the relaxation off (D -> 0) and no dilatancy, the mixing conserves the pore-pressure content:
    sum(lambda V) = lambda_0 V_0 + lambda_bed (eroded volume); flow + outflow - initial = eroded to round-off."""
    res = erodible_case({"model": "evolving", "initial_ratio": 0.3, "hydraulic_diffusivity": 1e-30})
    ds = res.dataset
    v0 = ds.attrs["initial_volume"]
    bal = ds["flow_volume"].values + ds["outflow_volume"].values - v0 - ds["eroded_volume"].values
    assert np.all(np.abs(bal) < 1e-10 * v0)
    assert ds["outflow_volume"].values[-1] == 0.0
    eroded = ds["eroded_volume"].values
    assert eroded[-1] > 0.1 * v0  # the bed matters
    for snap, e in zip(res.snapshots, eroded):
        content = float(np.sum(snap["pore_pressure_ratio"] * snap["volume"]))
        assert content == pytest.approx(0.3 * v0 + 0.9 * e, rel=1e-12)
    # the same flow with the constant model entrains differently but keeps the same identity
    const = erodible_case({"model": "constant"}).dataset
    bal = const["flow_volume"].values + const["outflow_volume"].values - v0 - const["eroded_volume"].values
    assert np.all(np.abs(bal) < 1e-10 * v0)


@pytest.mark.parametrize("pore", [
    {"hydraulic_diffusivity": 1e6, "dilatancy_coefficient": 1e3},
    {"hydraulic_diffusivity": 1e-30, "dilatancy_coefficient": -1e3},
    {"hydraulic_diffusivity": 1e-30, "dilatancy_coefficient": 1e3, "initial_ratio": 1.0},
])
def test_the_ratio_stays_in_the_unit_interval_on_stiff_input(pore):
    res = erodible_case({"model": "evolving", "initial_ratio": 0.5, **pore}, end_time=1.0, bed_lambda=1.0)
    for snap in res.snapshots:
        lam = snap["pore_pressure_ratio"]
        assert np.all(np.isfinite(lam)) and lam.min() >= 0.0 and lam.max() <= 1.0
    final = res.snapshots[-1]["pore_pressure_ratio"]
    if pore["dilatancy_coefficient"] < 0:
        assert final.min() == pytest.approx(1.0, abs=1e-12)  # contraction liquefies all that moves
    ds = res.dataset
    bal = ds["flow_volume"].values + ds["outflow_volume"].values - ds.attrs["initial_volume"] - ds["eroded_volume"].values
    assert np.all(np.abs(bal) < 1e-10 * ds.attrs["initial_volume"])


def test_gauge_pore_pressure_of_a_uniform_layer():
    """gauge_pore_pressure (kPa) across a uniform 1 m layer on 35 deg: lambda rho g cos(theta) h."""
    terrain = inclined_plane(35.0, length=30.0, width=12.0, cell=0.5, release_length=20.0, h0=1.0)
    xg = 10.0 * math.cos(math.radians(35.0))
    gauges = [{"name": "mid", "line": [[xg, -2.0], [xg, 2.0]]}]
    ds = run(terrain, {"friction": {"friction_angle_deg": 30.0, "manning_n": 0.0, "pore_pressure_ratio": 0.6},
                       "time": {"end_time": 0.2, "output_interval": 0.1}}, snapshots=False, gauges=gauges).dataset
    assert ds["gauge_pore_pressure"].attrs["units"] == "kPa"
    p0 = float(ds["gauge_pore_pressure"].values[0, 0])
    assert p0 == pytest.approx(1e-3 * 0.6 * 2000.0 * G * math.cos(math.radians(35.0)) * 1.0, rel=0.01)
