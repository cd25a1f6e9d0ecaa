"""Structures (terrain.structures): obstacles added to the elevation and recorded in terrain.nc; a
wall higher than the flow stops it (no particle passes, the volume stays), a low one is overtopped."""

import json

import numpy as np
import pytest

from dfpipe.bookkeeping import scene_input_files
from dfpipe.errors import InputError
from dfpipe.runout.simulate import simulate
from dfpipe.scene import validate
from dfpipe.terrain.build import build_terrain

SIDE_WALLS = [{"name": "left", "box": [0.0, 0.0, 40.0, 0.5], "height": 2.0},
              {"name": "right", "box": [0.0, 5.5, 40.0, 6.0], "height": 2.0}]


def channel_scene(structures, **runout):
    """A 15-degree plane 40 m long and 6 m wide (x descending), a 5 x 4 m release 0.5 m thick
    between two 2 m side walls (so no material leaves the channel sideways)."""
    scene = validate({"name": "walls", "terrain": {"source": "inclined_plane", "slope_deg": 15.0, "cell_size": 0.5,
                                                   "length": 40.0, "width": 6.0, "structures": structures},
                      "release": [{"box": [2.0, 1.0, 7.0, 5.0], "thickness": 0.5}],
                      "runout": {"particles": {"spacing": 0.5},
                                 "friction": {"friction_angle_deg": 10.0, "manning_n": 0.05},
                                 "time": {"end_time": 12.0, "output_interval": 0.5}, **runout}},
                     "scene.schema.yaml", "walls.yaml")
    scene["_file"] = "walls.yaml"
    return scene


def test_structures_raise_the_elevation_and_are_recorded():
    plain = channel_scene([])
    plain["terrain"].pop("structures")
    base = build_terrain(plain)
    walls = SIDE_WALLS + [{"name": "low", "box": [20.0, 0.0, 21.0, 6.0], "height": 0.5},
                          {"name": "high", "box": [20.0, 2.0, 21.0, 4.0], "height": 1.5}]
    ds = build_terrain(channel_scene(walls))
    assert "structure_height" not in base and ds["structure_height"].attrs["units"] == "m"
    h = ds["structure_height"].values
    assert np.array_equal(ds["elevation"].values, base["elevation"].values + h)
    x, y = ds["x"].values, ds["y"].values
    col = (x >= 20.0) & (x < 21.0)
    mid = (y >= 2.0) & (y < 4.0)
    assert np.all(h[np.ix_(mid, col)] == 1.5)  # overlap: the highest counts
    assert np.all(h[np.ix_((y >= 0.5) & (y < 2.0), col)] == 0.5)
    assert np.all(h[:, (x >= 0.0)][y < 0.5] == 2.0)
    assert np.all(h[np.ix_((y > 0.5) & (y < 5.5), (x < 20.0) | (x >= 21.0))] == 0.0)


def test_structure_errors_name_the_structure(tmp_path):
    with pytest.raises(InputError, match="needs a height") as exc:
        build_terrain(channel_scene([{"name": "w", "box": [20.0, 0.0, 21.0, 6.0]}]))
    assert exc.value.key == "terrain.structures[0] (w).height"
    with pytest.raises(InputError, match="covers no cell centre") as exc:
        build_terrain(channel_scene([{"box": [100.0, 0.0, 101.0, 6.0], "height": 1.0}]))
    assert exc.value.key == "terrain.structures[0]"
    with pytest.raises(InputError):
        channel_scene([{"box": [20.0, 0.0, 21.0, 6.0], "height": -1.0}])


def test_structure_polygon_is_a_declared_terrain_input(tmp_path):
    gj = tmp_path / "house.geojson"
    gj.write_text(json.dumps({"type": "Polygon", "coordinates": [[[10, 2], [12, 2], [12, 4], [10, 4], [10, 2]]]}))
    scene = channel_scene([{"name": "house", "polygon": str(gj), "height": 4.0}])
    assert str(gj) in scene_input_files(scene)
    ds = build_terrain(scene)
    assert float(ds["structure_height"].sum()) * 0.25 == pytest.approx(4.0 * 4.0)


def test_high_wall_stops_the_flow_and_a_low_one_is_overtopped():
    """Release 5 x 4 m, 0.5 m thick, down a 15-degree channel (Coulomb 10 degrees, Manning 0.05) to
    a wall across it at x = 20-21 m. Measured: 3 m high, the flow (at most 2.8 m/s, run-up
    u^2 / 2 g = 0.39 m) stops behind it, the farthest particle at x = 19.57 m, no outflow, volume
    kept to one unit in the last place; 0.1 m high, 6.15 of the 10.35 m3 are past it at 12 s."""
    high = simulate(build_terrain(channel_scene(SIDE_WALLS + [{"name": "wall", "box": [20.0, 0.0, 21.0, 6.0],
                                                              "height": 3.0}])), channel_scene([]), snapshots=True)
    ds = high.dataset
    v0 = ds.attrs["initial_volume"]
    assert max(float(s["x"].max()) for s in high.snapshots) < 20.0  # never onto the wall's face
    assert np.all(ds["outflow_volume"].values == 0.0)
    assert np.max(np.abs(ds["flow_volume"].values - v0)) <= 1e-13 * v0
    x = ds["x"].values
    assert np.all(np.nan_to_num(ds["peak_flow_thickness"].values[:, x > 21.0]) == 0.0)  # nothing behind the wall
    assert float(ds["time"][-1]) == 12.0
    low = simulate(build_terrain(channel_scene(SIDE_WALLS + [{"name": "wall", "box": [20.0, 0.0, 21.0, 6.0],
                                                             "height": 0.1}])), channel_scene([]), snapshots=True)
    last = low.snapshots[-1]
    past = float(last["volume"][last["x"] > 21.0].sum())
    assert past > 0.4 * v0
    assert np.max(np.abs(low.dataset["flow_volume"].values - v0)) <= 1e-13 * v0
