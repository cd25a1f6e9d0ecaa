"""Bed-load laws and the parameter table."""

import csv
import math

import numpy as np
import pytest

from dfpipe.errors import InputError
from dfpipe.sediment import bedload
from dfpipe.sediment.outputs import write_parameter_table
from dfpipe.sediment.rouse import fit_rouse, rouse_profile


def test_bedload_laws():
    assert bedload.bedload_qstar(0.047, "mpm") == 0.0
    assert bedload.bedload_qstar(0.147, "mpm") == pytest.approx(8 * 0.1**1.5)
    assert bedload.bedload_qstar(0.1495, "wong_parker") == pytest.approx(3.97 * 0.1**1.5)
    assert bedload.shields(1.0, 2500, 1000, 9.81, 0.002) == pytest.approx(1 / (1500 * 9.81 * 0.002))
    with pytest.raises(InputError):
        bedload.bedload_qstar(1.0, "nope")


def test_parameter_table(tmp_path):
    y = np.linspace(0.0025, 0.0975, 39)
    runs = []
    for gf, z in ((2.0, 5.0), (10.0, 1.0)):
        fit = fit_rouse(y, rouse_profile(y, 0.1, 0.02, z), 0.1)
        runs.append({"g_f": gf, "u_star": math.sqrt(gf * 0.09), "shields": gf * 0.09 / 29.43, "rouse": fit})
    rows = write_parameter_table(runs, tmp_path / "p.csv", tmp_path / "p.md")
    assert [r["class"] for r in rows] == ["bed load", "suspended load (100 %)"]
    with open(tmp_path / "p.csv") as fh:
        table = list(csv.reader(fh))
    assert table[0][0] == "g_f (m/s2)" and len(table) == 3
    assert float(table[1][3]) == pytest.approx(5.0, rel=1e-3)
    assert "bed load" in (tmp_path / "p.md").read_text()
