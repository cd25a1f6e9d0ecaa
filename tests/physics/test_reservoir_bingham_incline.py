"""A Bingham layer on a 20-degree incline (periodic, free surface; benchmarks/reservoir_bingham_incline.py):
it stops below h_c = tau_B/(rho g sin(theta)) and, thicker, flows over a plug of thickness h_c
(Coussot 1997; Liu & Mei 1989). Default scheme, h_c/l0 = 4."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parents[2] / "benchmarks"))

import reservoir_bingham_incline as bi  # noqa: E402


pytestmark = pytest.mark.usefixtures("numba_one_thread")  # tests/physics/conftest.py


def test_bingham_layer_stops_below_h_c_and_flows_over_a_plug_of_h_c_above():
    l0 = bi.HC / 4
    m, us, _, h = bi.layer(l0, 2 * bi.HC, t_end=1.2)
    exact = bi.RHO * bi.G * np.sin(bi.THETA) * (h - bi.HC) ** 2 / (2 * bi.ETA)
    # measured at h_c/l0 = 5: u_s 0.256 m/s against 0.242, h_c,MPS within 3 % of h_c
    assert us == pytest.approx(exact, rel=0.12)
    assert bi.hc_measured(us, h) == pytest.approx(bi.HC, rel=0.05)
    _, rest, _, _ = bi.layer(l0, 0.8 * bi.HC, t_end=1.2)
    assert abs(rest) < 0.01 * exact  # creep of the regularised law only (2e-4 m/s measured)
