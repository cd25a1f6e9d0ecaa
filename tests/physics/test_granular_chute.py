"""A tiny chute run (3-diameter layer, 0.07 m periodic cell): the static layer has the abstract's
bulk density, and the coarse-grained stresses carry the weight of the material above."""

import math

import numpy as np
import pytest

from dfpipe.errors import InputError
from dfpipe.granular import chute


def tiny(base, **kw):
    kw = {"base": base, "length": 0.07, "width": 0.07, "height": 0.06, "settle_time": 0.3, "flow_time": 0.3,
          "average_time": 0.15, "sample_interval": 0.01, **kw}
    return chute.ChuteSpec(**kw)


def test_rough_base_layer_carries_its_weight():
    spec = tiny("rough", theta_deg=20.0)  # below the stopping angle: a static layer, stresses in balance
    res = chute.run(spec)
    s = res.summary
    assert s["base_particles"] >= 8 and s["flowing_particles"] == chute.particle_count(spec)
    assert s["static_bulk_density"] == pytest.approx(1515.0, rel=0.15)
    p = res.profiles
    y, rho = p["y"], p["density"]
    th = math.radians(spec.theta_deg)
    for y_star in (0.035, 0.05):
        k = int(np.argmin(abs(y - y_star)))
        above = np.trapezoid(rho[k:], y[k:])
        assert p["sigma_yy"][k] == pytest.approx(9.81 * math.cos(th) * above, rel=0.05)
        assert -p["sigma_xy"][k] == pytest.approx(9.81 * math.sin(th) * above, rel=0.05)
    assert s["u_top"] < 0.01
    assert res.energy_ratio["samples"] > 0


def test_smooth_base_slides_and_reports_slip():
    res = chute.run(tiny("smooth", theta_deg=25.0))
    s = res.summary
    assert s["base_particles"] == 0
    assert s["slip_velocity"] > 0.05  # the layer moves over the flat wall
    t = res.energy_ratio
    assert math.isfinite(t["t96"]) or t["t96"] == math.inf
    assert t["quantiles"]["0.5"] <= t["t96"]


def test_spec_errors():
    with pytest.raises(InputError, match="base"):
        chute.ChuteSpec(base="bumpy").check()
    with pytest.raises(InputError, match="flow_time"):
        chute.ChuteSpec(average_time=10.0, flow_time=1.0).check()
