"""Overflow over the embankment crest against the broad-crested weir law (benchmarks/reservoir_weir.py):
C_d = Q / ((2/3) sqrt(2 g) H^{3/2}) rises towards 1/sqrt(3) = 0.577 (Henderson 1966) as l0 falls.
Measured with the default scheme: 0.296, 0.389, 0.456, 0.501 at l0 0.02, 0.014, 0.01, 0.007 m
(observed order 1.1-1.3); the 10 % target is not reached at 0.007 m (-13 %)."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[2] / "benchmarks"))

import reservoir_weir as weir  # noqa: E402


pytestmark = pytest.mark.usefixtures("numba_one_thread")  # tests/physics/conftest.py


def test_weir_discharge_coefficient_approaches_the_broad_crested_value():
    coarse = weir.weir(0.02)
    fine = weir.weir(0.014)
    assert 0.25 < coarse["cd"] < fine["cd"] < 1.05 * weir.CD_REF
    # the error falls at about first order (measured 1.14 between these two)
    assert abs(fine["cd_error"]) < 0.8 * abs(coarse["cd_error"])
