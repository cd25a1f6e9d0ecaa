"""One ensemble member: its scene, its runout, its peak maps (the member file)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from dfpipe.intensity import classes
from dfpipe.ensemble import sampling
from dfpipe.errors import InputError
from dfpipe.variables import Var, array

# A member file: the runout.nc peak maps below (float32, their runout.nc attributes) and these
# (written by member_dataset, shown in docs/interfaces.md); {scheme} is an intensity scheme.
VARIABLES = {
    "class_{scheme}": Var(("y", "x"), "1", "{scheme} class (0 none)"),
    "gauge_discharge": Var(("gauge", "time"), "m3 s-1", "discharge through the gauge line (the runout's series)",
                           "scenes with gauges"),
}
PEAKS = {  # member-file variable: (runout.nc variable, AvaFrame result type or None)
    "peak_flow_thickness": ("peak_flow_thickness", "pft"),
    "peak_speed": ("peak_speed", "pfv"),
    "peak_pressure": ("peak_pressure", "ppr"),
    "arrival_time": ("arrival_time", None),
}


def release_factor(terrain: xr.Dataset, release: dict) -> float:
    """Factor on the terrain's release thickness for release.volume / release.thickness_scale."""
    factor = float(release.get("thickness_scale", 1.0))
    if "volume" in release:
        h = np.nan_to_num(terrain["release_thickness"].values)
        nz = terrain["normal_z"].values if "normal_z" in terrain else np.ones_like(h)
        nz = np.where(np.isfinite(nz) & (nz > 0), nz, 1.0)
        dx = abs(float(terrain["x"][1] - terrain["x"][0]))
        dy = abs(float(terrain["y"][0] - terrain["y"][1]))
        v0 = float(np.sum(h / nz) * dx * dy)  # normal thickness over the sloping area, as the terrain stage
        if v0 <= 0:
            raise InputError("no release volume to scale", key="release_thickness")
        factor *= release["volume"] / v0
    return factor


def member_row(scene: dict, index: int, samples: dict | None, table: str | None = None) -> dict:
    """Member ``index``'s values: its row of the member table (``dfpipe ensemble sample``) when one
    is given, else drawn again from the scene's block (the same values; the table saves a member
    job the sampler's imports)."""
    if table is not None:
        return _table_row(scene, index, table)
    rows = sampling.member_table(scene, samples)
    _check_index(scene, index, len(rows))
    return rows.iloc[index].to_dict()


def _check_index(scene: dict, index: int, members: int) -> None:
    if not 0 <= index < members:
        raise InputError(f"member {index} is outside 0..{members - 1}", file=scene.get("_file"),
                         key="ensemble.members")


def _table_row(scene: dict, index: int, path: str) -> dict:
    """Row ``index`` of a member table, checked against the scene: exactly the block's columns
    (member, its parameter keys, and bingham_u with tau_y and eta_B where the block draws joint
    Bingham samples), one row per member in order, each value finite and inside its key's range."""
    import csv

    block = scene["ensemble"]
    _check_index(scene, index, int(block["members"]))
    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise InputError(f"cannot read the member table: {err}", file=str(path)) from None
    params = sampling.parameters_of(scene)
    expected = ["member", *(p.key for p in params)]
    if block.get("bingham_samples"):
        expected += [sampling.BINGHAM_U, *sampling.BINGHAM_KEYS]
    columns = list(rows[0]) if rows else []
    if sorted(columns) != sorted(expected):
        odd = sorted(set(expected) ^ set(columns)) or ["member"]
        raise InputError(f"the member table's columns are not the block's (differing: {', '.join(odd)}; "
                         "written for another ensemble block?)", file=str(path), key=odd[0])
    names = [r["member"] for r in rows]
    if names != [sampling.member_name(i) for i in range(int(block["members"]))]:
        raise InputError(f"the member table has {len(rows)} rows, not the block's {block['members']} members "
                         "m0000, m0001, ... in order (written for another ensemble block?)", file=str(path),
                         key="ensemble.members")
    row = {"member": names[index]}
    for key in expected[1:]:
        try:  # float() reads the shortest round-trip form back exactly
            row[key] = float(rows[index][key])
        except (TypeError, ValueError):
            row[key] = float("nan")
        if not np.isfinite(row[key]):  # also the joint Bingham columns, which have no schema range here
            raise InputError(f"member {names[index]}: {rows[index][key]!r} is not a finite number",
                             file=str(path), key=key)
    for p in params:
        try:
            sampling.check_bounds(p, np.array([row[p.key]]), str(path))
        except InputError:
            raise InputError(f"member {names[index]}: {p.key} = {row[p.key]:.6g} is outside the key's range",
                             file=str(path), key=p.key) from None
    return row


def run_member(scene: dict, terrain: xr.Dataset, index: int, samples: dict | None = None,
               terrain_file: str = "terrain.nc", progress=None, table: str | None = None) -> xr.Dataset:
    """Run member ``index`` of the scene's ensemble; return its member dataset (peak maps, classes).
    ``table``: the member table to take its values from (``member_row``)."""
    from dfpipe.runout.simulate import simulate

    row = member_row(scene, index, samples, table)
    s, release = sampling.member_scene(scene, row)
    t = terrain
    if release:
        t = terrain.copy()
        t["release_thickness"] = terrain["release_thickness"] * release_factor(terrain, release)
    result = simulate(t, s, progress=progress, terrain_file=terrain_file)
    return member_dataset(result.dataset, scene, index, row)


def member_dataset(runout: xr.Dataset, scene: dict, index: int, row: dict) -> xr.Dataset:
    """The peak maps of one runout (runout.nc content) as a member file, with class maps."""
    ds = xr.Dataset(coords={"y": runout["y"].values, "x": runout["x"].values})
    for name, (src, _) in PEAKS.items():
        ds[name] = xr.DataArray(runout[src].values.astype(np.float32), dims=("y", "x"), attrs=dict(runout[src].attrs))
    peaks = {q: ds[q].values for q in classes.QUANTITIES}
    for scheme, table in scene["ensemble"]["intensity"].items():
        names = [c["name"] for c in table]
        dims, values, a = array(VARIABLES, "class_{scheme}", classes.class_map(table, peaks), scheme=scheme)
        ds[f"class_{scheme}"] = (dims, values, {
            **a, "flag_values": np.arange(len(names) + 1, dtype=np.int8),
            "flag_meanings": " ".join(["none", *names]), "rules": "; ".join(classes.describe(table))})
    if "gauge_discharge" in runout.variables and "gauge" in runout.coords:
        ds.coords["gauge"] = ("gauge", [str(g) for g in runout["gauge"].values])
        ds.coords["time"] = ("time", runout["time"].values.astype(np.float64), {"units": "s"})
        ds["gauge_discharge"] = array(VARIABLES, "gauge_discharge",
                                      np.nan_to_num(runout["gauge_discharge"].values.astype(np.float64)))
    ro = scene.get("runout") or {}
    ds.attrs.update(member=sampling.member_name(index), member_index=int(index), scene=str(scene.get("name", "")),
                    end_time=float(((ro.get("time") or {}).get("end_time")) or float(runout["time"][-1])),
                    initial_volume=float(runout.attrs.get("initial_volume", np.nan)),
                    steps=int(runout.attrs.get("steps", 0)), stop_reason=str(runout.attrs.get("stop_reason", "")),
                    solver_wall_time_s=float(runout.attrs.get("solver_wall_time_s", np.nan)),
                    final_time=float(runout["time"][-1]) if "time" in runout.coords else np.nan)
    for key, value in row.items():
        if key != "member":
            ds.attrs[f"value:{key}"] = float(value)
    return ds


def read_member(path: str) -> xr.Dataset:
    from dfpipe.io.grid import read_netcdf

    ds = read_netcdf(path)
    for name in PEAKS:
        if name not in ds:
            raise InputError("variable missing (not an ensemble member file?)", file=str(path), key=name)
    return ds
