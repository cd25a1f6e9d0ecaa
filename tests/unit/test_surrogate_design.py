"""Design sizes, levels and ordering (standard constructions, counted independently)."""

import itertools

import numpy as np
import pytest

from dfpipe.errors import InputError
from dfpipe.scene import validate
from dfpipe.surrogate.design import design_table

LEVELS = {"tau_B": [3, 15, 60], "eta_B": [0.01, 0.3, 10], "slope_deg": [5, 10, 15], "water_level": [0.11, 0.18, 0.25]}


def config(kind, **factors):
    block = {"scene": "lab", "design": {"type": kind, "factors": {**LEVELS, **factors}}}
    return validate(block, "capture.schema.yaml", "study.yaml")


def coded(table):
    """Codes -1/0/+1 of each point from the level lists."""
    return np.array([[LEVELS[f].index(v) - 1 for f, v in row.items()] for row in table.to_dict("records")])


def test_full_factorial_is_every_combination_once():
    table = design_table(config("full_factorial"))
    assert list(table.columns) == ["tau_B", "eta_B", "slope_deg", "water_level"]
    assert len(table) == 81
    expected = set(itertools.product(*LEVELS.values()))
    assert set(map(tuple, table.to_numpy())) == {tuple(map(float, p)) for p in expected}
    assert table.iloc[0].tolist() == [3.0, 0.01, 5.0, 0.11] and table.iloc[1].tolist() == [3.0, 0.01, 5.0, 0.18]


def test_box_behnken_four_factors_is_24_edges_plus_centre():
    table = design_table(config("box_behnken"))
    assert len(table) == 25 and not table.duplicated().any()
    c = coded(table)
    centre = np.all(c == 0, axis=1)
    assert centre.sum() == 1
    edges = c[~centre]
    # every edge point has exactly two factors at +-1 and the others at the centre
    assert np.all(np.sum(edges != 0, axis=1) == 2)
    for i, j in itertools.combinations(range(4), 2):
        pair = edges[(edges[:, i] != 0) & (edges[:, j] != 0)]
        assert {tuple(p) for p in pair[:, [i, j]]} == set(itertools.product((-1, 1), repeat=2))


def test_face_centred_four_factors_is_16_corners_8_faces_centre():
    table = design_table(config("face_centred"))
    assert len(table) == 16 + 8 + 1 and not table.duplicated().any()
    c = coded(table)
    nonzero = np.sum(c != 0, axis=1)
    assert (nonzero == 4).sum() == 16 and (nonzero == 1).sum() == 8 and (nonzero == 0).sum() == 1


def test_fixed_factor_reduces_the_design():
    table = design_table(config("box_behnken", slope_deg=[10]))
    assert len(table) == 4 * 3 + 1  # Box-Behnken in 3 factors
    assert set(table["slope_deg"]) == {10.0}


def test_two_level_factorial_and_deterministic_order():
    cfg = config("full_factorial", tau_B=[60, 3], eta_B=[0.01, 0.3], slope_deg=[10], water_level=[0.25, 0.11])
    a, b = design_table(cfg), design_table(cfg)
    assert len(a) == 8 and a.equals(b)
    assert a["tau_B"].tolist()[:4] == [3.0] * 4  # levels sorted, first factor slowest


def test_response_surface_design_needs_three_levels():
    with pytest.raises(InputError, match="exactly 3 levels") as err:
        design_table(config("face_centred", tau_B=[3, 60]), file="study.yaml")
    assert err.value.key == "capture.design.factors.tau_B" and err.value.file == "study.yaml"
    with pytest.raises(InputError, match="at least 3 varying"):
        design_table(config("box_behnken", slope_deg=[10], water_level=[0.2]))
