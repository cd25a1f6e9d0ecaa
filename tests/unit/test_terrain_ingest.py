"""Terrain ingestion against closed forms: planes, reprojection, NODATA, CF output."""

import json
import math

import numpy as np
import pytest
import rasterio
import xarray as xr
from terrain_helpers import plane, write_raster, write_scene

from dfpipe.cli import main
from dfpipe.scene import load_scene
from dfpipe.terrain import build_terrain
from dfpipe.terrain.synthetic import flume_angle, usgs_flume

A, B = 0.3, -0.2  # dz/dx, dz/dy of the test plane


def ingest(tmp_path, terrain: dict, **extra):
    scene = {"terrain": terrain, "release": [{"box": [120, 120, 160, 160], "thickness": 1.0}], **extra}
    return build_terrain(load_scene(write_scene(tmp_path / "s.yaml", scene)))


@pytest.fixture
def plane_tif(tmp_path):
    z = plane(40, 30, 100.0, 400.0, 10.0, A, B, 500.0)
    return write_raster(tmp_path / "plane.tif", z, 100.0, 400.0, 10.0)


def test_plane_slope_normal_aspect(tmp_path, plane_tif):
    ds = ingest(tmp_path, {"source": "file", "path": str(plane_tif)})
    norm = math.sqrt(1 + A**2 + B**2)
    assert np.allclose(ds.slope, math.degrees(math.atan(math.hypot(A, B))), atol=1e-6)
    assert np.allclose(ds.normal_x, -A / norm, atol=1e-6)
    assert np.allclose(ds.normal_y, -B / norm, atol=1e-6)
    assert np.allclose(ds.normal_z, 1 / norm, atol=1e-6)
    assert np.allclose(ds.curvature, 0.0, atol=1e-9)
    # downslope direction (-A, -B) = (west, north): clockwise from north
    assert np.allclose(ds.aspect, math.degrees(math.atan2(-A, -B)) % 360, atol=1e-6)


def test_crop_and_resample_bilinear_is_exact_on_a_plane(tmp_path, plane_tif):
    ds = ingest(tmp_path, {"source": "file", "path": str(plane_tif), "extent": [150, 150, 450, 350],
                           "cell_size": 5.0})
    assert ds.elevation.shape == (40, 60)
    assert ds.x.values[0] == pytest.approx(152.5) and ds.y.values[0] == pytest.approx(347.5)
    exact = A * ds.x.values[None, :] + B * ds.y.values[:, None] + 500.0
    inner = (slice(1, -1), slice(1, -1))
    assert np.allclose(ds.elevation.values[inner], exact[inner], atol=1e-6)


def test_release_volume_scaling(tmp_path, plane_tif):
    ds = ingest(tmp_path, {"source": "file", "path": str(plane_tif)},
                release=[{"box": [120, 120, 160, 160], "volume": 250.0}])
    vol = float((ds.release_thickness / ds.normal_z).sum()) * 100.0
    assert vol == pytest.approx(250.0, rel=1e-12)


def test_geographic_raster_is_reprojected_to_utm(tmp_path):
    from pyproj import Transformer

    lon = 15.0 + (np.arange(60) + 0.5) * 0.001
    lat = 47.0 - (np.arange(40) + 0.5) * 0.001
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32633", always_xy=True)
    e, n = to_utm.transform(*np.meshgrid(lon, lat))
    z = 0.01 * e + 0.02 * n  # a plane in UTM coordinates
    path = write_raster(tmp_path / "geo.tif", z, 15.0, 47.0, 0.001, crs="EPSG:4326")
    scene = {"terrain": {"source": "file", "path": str(path), "cell_size": 20.0},
             "release": [{"box": [float(e.mean()) - 50, float(n.mean()) - 50, float(e.mean()) + 50, float(n.mean()) + 50]}]}
    ds = build_terrain(load_scene(write_scene(tmp_path / "s.yaml", scene)))
    assert "32633" in ds.attrs["crs_wkt"] or "UTM zone 33N" in ds.attrs["crs_wkt"]
    exact = 0.01 * ds.x.values[None, :] + 0.02 * ds.y.values[:, None]
    ok = np.isfinite(ds.elevation.values)
    assert ok.mean() > 0.8
    # away from the rim of the rotated footprint (where bilinear has one-sided support)
    inner = (abs(ds.x.values[None, :] - e.mean()) < 1500) & (abs(ds.y.values[:, None] - n.mean()) < 1500)
    assert inner.sum() > 10000 and ok[inner].all()
    assert np.allclose(ds.elevation.values[inner], exact[inner], atol=1e-3)


def test_nodata_small_holes_filled_large_masked(tmp_path):
    z = plane(40, 40, 0.0, 400.0, 10.0, A, B, 500.0)
    z[5, 5] = np.nan  # small hole: filled
    z[20:30, 20:30] = np.nan  # 100 cells: masked
    path = write_raster(tmp_path / "holes.tif", z, 0.0, 400.0, 10.0)
    ds = ingest(tmp_path, {"source": "file", "path": str(path), "fill_max_cells": 25},
                release=[{"box": [10, 300, 60, 350]}])
    assert ds.attrs["nodata_cells_filled"] == 1
    assert float(ds.elevation[5, 5]) == pytest.approx(z[5, 4] + A * 10, abs=1e-6)
    assert int((ds.valid == 0).sum()) == 100
    assert np.isnan(ds.elevation.values[25, 25])


def test_release_on_nodata_is_an_error_naming_the_block(tmp_path):
    from dfpipe.errors import InputError

    z = plane(40, 40, 0.0, 400.0, 10.0, A, B, 500.0)
    z[20:30, 20:30] = np.nan
    path = write_raster(tmp_path / "holes.tif", z, 0.0, 400.0, 10.0)
    with pytest.raises(InputError, match=r"release\[0\].*NODATA"):
        ingest(tmp_path, {"source": "file", "path": str(path)}, release=[{"box": [150, 50, 260, 250]}])
    with pytest.raises(InputError, match=r"erodible_bed.areas\[0\].*NODATA"):
        ingest(tmp_path, {"source": "file", "path": str(path)}, release=[{"box": [10, 300, 60, 350]}],
               erodible_bed={"areas": [{"box": [150, 50, 260, 250], "depth": 0.2}]})


def test_ascii_grid_with_prj_and_without(tmp_path):
    from dfpipe.errors import InputError

    z = plane(30, 20, 1000.0, 2000.0, 10.0, A, B, 100.0)
    asc = write_raster(tmp_path / "g.asc", z, 1000.0, 2000.0, 10.0, crs="EPSG:6670", driver="AAIGrid")
    assert (tmp_path / "g.prj").exists()
    rel = [{"box": [1050, 1850, 1100, 1900]}]
    ds = ingest(tmp_path, {"source": "file", "path": str(asc)}, release=rel)
    assert "JGD2011" in ds.attrs["crs_wkt"] or "Japan" in ds.attrs["crs_wkt"]
    (tmp_path / "g.prj").unlink()
    with pytest.raises(InputError, match="no CRS") as err:
        ingest(tmp_path, {"source": "file", "path": str(asc)}, release=rel)
    assert err.value.key == "crs"
    ds = ingest(tmp_path, {"source": "file", "path": str(asc)}, release=rel, crs="EPSG:6670")
    assert np.allclose(ds.slope, math.degrees(math.atan(math.hypot(A, B))), atol=1e-6)


def test_netcdf_input_and_cf_output_readable_by_gdal(tmp_path, plane_tif):
    out = tmp_path / "t.nc"
    scene = write_scene(tmp_path / "s.yaml", {"terrain": {"source": "file", "path": str(plane_tif)},
                                              "release": [{"box": [120, 120, 160, 160]}]})
    assert main(["terrain", str(scene), "-o", str(out)]) == 0
    with rasterio.open(f"netcdf:{out}:elevation") as src, rasterio.open(plane_tif) as ref:
        assert src.crs == ref.crs
        assert src.transform.almost_equals(ref.transform)
        assert np.allclose(src.read(1), ref.read(1))
    ds = xr.open_dataset(out)
    assert ds.attrs["Conventions"] == "CF-1.8"
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs or name == "crs", name
        if var.ndim == 2:
            assert var.attrs["grid_mapping"] == "crs"
    assert ds.x.attrs["standard_name"] == "projection_x_coordinate"
    # our own netCDF is a valid terrain input too
    scene2 = write_scene(tmp_path / "s2.yaml", {"terrain": {"source": "file", "path": str(out),
                                                            "variable": "elevation"},
                                                "release": [{"box": [120, 120, 160, 160]}]})
    ds2 = build_terrain(load_scene(scene2))
    assert np.allclose(ds2.elevation, ds.elevation)


def test_geojson_polygon_and_gauge_line(tmp_path, plane_tif):
    poly = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": {
        "type": "Polygon", "coordinates": [[[200, 200], [300, 200], [300, 300], [200, 300], [200, 200]]]}}]}
    (tmp_path / "p.geojson").write_text(json.dumps(poly))
    ds = ingest(tmp_path, {"source": "file", "path": str(plane_tif)},
                erodible_bed={"areas": [{"polygon": str(tmp_path / "p.geojson"), "depth": 0.3}]},
                gauges=[{"name": "g", "line": [[250, 110], [250, 390]]}])
    assert float((ds.erodible_depth > 0).sum()) * 100 == pytest.approx(100 * 100)
    assert float(ds.erodible_depth.max()) == pytest.approx(0.3)
    cols = np.unique(np.nonzero(ds.gauge_mask.values)[1])
    assert set(ds.x.values[cols]).issubset({245.0, 255.0}) and ds.attrs["gauge_names"] == "g"


def test_inclined_plane_generator_any_slope(tmp_path):
    for slope in (0.0, 22.0, 35.0, 60.0):
        ds = ingest(tmp_path, {"source": "inclined_plane", "slope_deg": slope, "cell_size": 2.0,
                               "length": 300, "width": 300})
        assert np.allclose(ds.slope, slope, atol=1e-9)
        if slope:
            assert np.allclose(ds.aspect, 90.0)  # descends towards +x (east)


def test_usgs_flume_geometry():
    x, y, z = usgs_flume(0.25)
    assert math.degrees(flume_angle(np.array([10.0]))[0]) == pytest.approx(31.0)
    assert math.degrees(flume_angle(np.array([100.0]))[0]) == pytest.approx(2.5)
    row = np.argmin(abs(y - 1.0))
    dzdx = np.gradient(z[row], x)
    upper = (x > 5) & (x < 60)
    assert np.allclose(np.degrees(np.arctan(-dzdx[upper])), 31.0, atol=0.05)
    far = x > 80 + 15
    assert np.allclose(np.degrees(np.arctan(-dzdx[far][1:-1])), 2.5, atol=0.05)
    wall = np.argmin(abs(y + 0.3))
    mid = np.argmin(abs(x - 30))
    assert z[wall, mid] - z[row, mid] == pytest.approx(1.6, abs=1e-9)
    # headgate at x = 0, bed length to the slope break 78 m (horizontal 78 cos 31)
    assert x.min() < -4.7 * math.cos(math.radians(31))
