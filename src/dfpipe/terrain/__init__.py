"""Terrain ingestion: rasters or synthetic generators onto the scene grid.

``build_terrain(scene)`` returns the terrain dataset described in
docs/interfaces.md (elevation, slope, aspect, unit normal, curvature, and the
rasterised release, erodible bed, gauges and reservoir footprint).
"""

from dfpipe.terrain.build import build_terrain

__all__ = ["build_terrain"]
