"""Viscometer CSV: unit conversions and bad input (one InputError naming file, row and column)."""

import math

import numpy as np
import pytest

from dfpipe.errors import InputError
from dfpipe.rheology.couette import Geometry, angular_velocity, newtonian_shear_rate
from dfpipe.rheology.io import read_viscometer_csv

GEO = Geometry(0.004, 0.0116, 0.05)
RPM = [5, 10, 20, 50, 100]


def _csv(tmp_path, header, rows, name="v.csv"):
    p = tmp_path / name
    p.write_text("# test file\n" + header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return p


def _rows(reading="{v}", sample="A", w="55", extra=""):
    return [f"{sample},65,{w},2.62,{r},{reading.format(v=10 + i)}{extra}" for i, r in enumerate(RPM)]


def test_torque_readings_and_percent_units(tmp_path):
    p = _csv(tmp_path, "sample,fines [%],w [%],g_s [-],speed [rpm],torque [mN m]", _rows())
    r = read_viscometer_csv(p, GEO)
    tau = (10 + np.arange(5)) * 1e-3 / (2 * math.pi * 0.05 * 0.004**2)
    assert r.reading == "torque"
    assert r.steps["tau_b"].to_numpy() == pytest.approx(tau)
    assert r.steps["omega"].to_numpy() == pytest.approx(2 * math.pi * np.array(RPM) / 60)
    s = r.samples.loc["A"]
    assert s["c_v"] == pytest.approx(1 / (1 + 0.55 * 2.62)) and s["fines"] == pytest.approx(0.65)


def test_apparent_viscosity_readings(tmp_path):
    p = _csv(tmp_path, "sample,fines [%],w [-],g_s,speed [rpm],apparent_viscosity [mPa s]", _rows(w="0.55"))
    r = read_viscometer_csv(p, GEO)
    rate = newtonian_shear_rate(angular_velocity(np.array(RPM, float)), GEO.alpha)
    assert r.steps["tau_b"].to_numpy() == pytest.approx((10 + np.arange(5)) * 1e-3 * rate)


def test_c_v_column_without_g_s(tmp_path):
    rows = [f"B,0.41,{r},{20 + r / 10}" for r in RPM]
    r = read_viscometer_csv(_csv(tmp_path, "sample,c_v [-],speed [rpm],shear_stress [Pa]", rows), GEO)
    assert r.samples.loc["B", "c_v"] == pytest.approx(0.41)


HEADER = "sample,fines [%],w [%],g_s [-],speed [rpm],shear_stress [Pa]"


@pytest.mark.parametrize("header,rows,where,what", [
    ("sample,fines [%],w [%],g_s [-],shear_stress [Pa]", [f"A,65,55,2.62,{v}" for v in range(5)],
     "column 'speed'", "missing column"),
    ("sample,fines [%],w [%],g_s [-],speed [rpm],shear_stress [kPa s]", _rows(), "column 'shear_stress [kPa s]'",
     "unit"),
    ("sample,fines [%],w [%],g_s [-],speed [rpm],stress [Pa]", _rows(), "column 'stress [Pa]'", "unknown column"),
    (HEADER, _rows()[:2] + ["A,65,55,2.62,-20,12"] + _rows()[3:], "row 3 (line 5), column 'speed [rpm]'",
     "out of range"),
    (HEADER, _rows()[:3] + ["A,65,55,2.62,50,abc"] + _rows()[4:], "row 4 (line 6), column 'shear_stress [Pa]'",
     "'abc' is not a number"),
    (HEADER, _rows()[:1] + ["A,65,55,2.62,10,"] + _rows()[2:], "row 2 (line 4), column 'shear_stress [Pa]'",
     "empty cell"),
    (HEADER, _rows()[:4] + ["A,65,60,2.62,100,14"], "row 5 (line 7), column 'w [%]'", "differs"),
    (HEADER, _rows()[:3], "sample 'A'", "at least 4 distinct speeds"),
    (HEADER, _rows()[:4] + ["A,65,55,0.5,100,14"], "row 5 (line 7), column 'g_s [-]'", "out of range"),
    ("sample,fines [%],w [%],speed [rpm],shear_stress [Pa]", [f"A,65,55,{r},1" for r in RPM], "column 'g_s'",
     "missing column"),
    ("sample,w [%],g_s,speed [rpm],torque [N m],shear_stress [Pa]", [f"A,55,2.6,{r},1,1" for r in RPM],
     "torque|shear_stress", "exactly one"),
])
def test_bad_input_names_file_row_and_column(tmp_path, header, rows, where, what):
    p = _csv(tmp_path, header, rows)
    with pytest.raises(InputError) as e:
        read_viscometer_csv(p, GEO)
    msg = str(e.value)
    assert msg.startswith(str(p)) and where in msg and what in msg, msg


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_viscometer_csv(tmp_path / "none.csv", GEO)


@pytest.mark.parametrize("unit,factor", [("Pa.s", 1.0), ("Pa·s", 1.0), ("mPa.s", 1e-3), ("cP", 1e-3), ("P", 0.1)])
def test_unit_spellings(tmp_path, unit, factor):
    p = _csv(tmp_path, f"sample,c_v,speed [rpm],apparent_viscosity [{unit}]", [f"A,0.4,{r},2" for r in RPM])
    r = read_viscometer_csv(p, GEO)
    rate = newtonian_shear_rate(angular_velocity(np.array(RPM, float)), GEO.alpha)
    assert r.steps["tau_b"].to_numpy() == pytest.approx(2 * factor * rate)
