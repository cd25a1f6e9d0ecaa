"""The 2-D vertical section: approach slope, basin, embankment, water and debris.

x is horizontal (downstream), y vertical, the basin floor at y = 0. One wall
polyline (fluid on its left) runs down the back wall, the slope (angle theta),
the basin floor, up the embankment's upstream face (group ``UPSTREAM_FACE``,
where the load is measured), over the crest and down the downstream face onto
a short downstream floor. Particles start on a square lattice (spacing l0) whose
first layer is 0.5 l0 from the walls, so their number density starts at n0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dfpipe.reservoir.walls import Walls

UPSTREAM_FACE = 1
OTHER_WALLS = 0


@dataclass
class Section:
    walls: Walls
    slope_toe_x: float
    crest_upstream_x: float
    crest_downstream_x: float
    crest_height: float
    exit_x: float
    slope_top_y: float
    theta: float  # radians
    inlet_origin: np.ndarray  # point on the slope at its upstream end
    slope_dir: np.ndarray  # unit vector down the slope
    slope_normal: np.ndarray  # unit normal out of the slope


def build_section(g: dict, slope_deg: float) -> Section:
    """Walls from the block's ``geometry`` keys (all in metres)."""
    th = np.radians(slope_deg)
    ls, lb = g["slope_length"], g["basin_length"]
    hc, bc = g["crest_height"], g["crest_width"]
    su, sd = g["upstream_face_slope"], g["downstream_face_slope"]
    y_top = ls * np.sin(th)
    x_toe = ls * np.cos(th)
    x_e0 = x_toe + lb
    x_c0 = x_e0 + su * hc
    x_c1 = x_c0 + bc
    x_d = x_c1 + sd * hc
    x_exit = x_d + g["downstream_length"]
    back = y_top + max(1.0, 2.0 * hc)
    walls = Walls.from_polylines([
        ([(0.0, back), (0.0, y_top), (x_toe, 0.0), (x_e0, 0.0)], OTHER_WALLS),
        ([(x_e0, 0.0), (x_c0, hc)], UPSTREAM_FACE),
        ([(x_c0, hc), (x_c1, hc), (x_d, 0.0), (x_exit + 1.0, 0.0)], OTHER_WALLS),
    ])
    d = np.array([np.cos(th), -np.sin(th)])
    nrm = np.array([np.sin(th), np.cos(th)])
    return Section(walls, x_toe, x_c0, x_c1, hc, x_exit, y_top, th, np.array([0.0, y_top]), d, nrm)


def _inside_water(p, sec: Section, level: float, su: float) -> np.ndarray:
    x, y = p[:, 0], p[:, 1]
    above_slope = y > sec.slope_top_y - x * np.tan(sec.theta) if sec.theta > 0 else x > 0
    left_of_face = x < sec.crest_upstream_x - su * (sec.crest_height - y) if su > 0 else x < sec.crest_upstream_x
    return (y > 0) & (y < level) & above_slope & left_of_face


def _wall_distance(p, walls: Walls) -> np.ndarray:
    a = walls.seg[:, :2][None]
    b = walls.seg[:, 2:][None]
    q = p[:, None, :]
    t = np.clip(((q - a) * (b - a)).sum(-1) / ((b - a) ** 2).sum(-1), 0.0, 1.0)
    foot = a + t[..., None] * (b - a)
    return np.sqrt(((q - foot) ** 2).sum(-1)).min(axis=1)


def water_particles(sec: Section, level: float, su: float, l0: float) -> np.ndarray:
    """Lattice points inside the reservoir below ``level``, at least ~0.5 l0 from the walls."""
    if level <= 0:
        return np.zeros((0, 2))
    xs = (np.arange(int(sec.crest_upstream_x / l0) + 1) + 0.5) * l0
    ys = (np.arange(int(level / l0) + 1) + 0.5) * l0
    X, Y = np.meshgrid(xs, ys)
    p = np.c_[X.ravel(), Y.ravel()]
    p = p[_inside_water(p, sec, level, su)]
    if len(p):
        p = p[_wall_distance(p, sec.walls) > 0.45 * l0]
    return p


def block_particles(sec: Section, start: float, length: float, thickness: float, l0: float) -> np.ndarray:
    """A slope-aligned lattice block: ``start`` and ``length`` along the slope, ``thickness`` normal to it."""
    ni = max(1, int(round(length / l0)))
    nj = max(1, int(round(thickness / l0)))
    s = start + (np.arange(ni) + 0.5) * l0
    k = (np.arange(nj) + 0.5) * l0
    S, K = np.meshgrid(s, k)
    return sec.inlet_origin + S.ravel()[:, None] * sec.slope_dir + K.ravel()[:, None] * sec.slope_normal


def inlet_column(sec: Section, layers: int, l0: float) -> np.ndarray:
    k = (np.arange(layers) + 0.5) * l0
    return sec.inlet_origin + 0.5 * l0 * sec.slope_dir + k[:, None] * sec.slope_normal


def remove_overlaps(water: np.ndarray, debris: np.ndarray, l0: float) -> np.ndarray:
    """Water points closer than 0.9 l0 to a debris particle are dropped (debris wins)."""
    if len(water) == 0 or len(debris) == 0:
        return water
    from scipy.spatial import cKDTree

    d, _ = cKDTree(debris).query(water)
    return water[d > 0.9 * l0]
