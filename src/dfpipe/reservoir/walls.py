"""Polygon walls: line segments with the fluid on their left.

Each particle records up to ``MAX_CONTACTS`` wall contacts (distance, unit normal
pointing into the fluid, wall group). A segment counts when the particle's foot
point lies inside it (face contact); a particle that sees no face but is near a
segment end (a convex corner) gets one contact with that end point. Inside
corners therefore see two flat walls whose virtual lattices overlap in the
corner quadrant: a small over-estimate of the wall weight that pushes fluid
away from corners rather than into them.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dfpipe.dispatch import jit, particle_loop

from dfpipe.reservoir.kernel import table_value, weight

MAX_CONTACTS = 4


def polyline_segments(points, group: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Segments (S, 4) = ax, ay, bx, by of a polyline with the fluid on its left, and their group ids."""
    pts = np.asarray(points, dtype=float)
    seg = np.concatenate([pts[:-1], pts[1:]], axis=1)
    keep = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]) > 0
    seg = seg[keep]
    return seg, np.full(len(seg), group, np.int64)


# columns of Walls.geometry: end points, direction b - a, its squared length, unit left normal, bounding box
G_AX, G_AY, G_BX, G_BY, G_TX, G_TY, G_LEN2, G_NX, G_NY, G_XMIN, G_XMAX, G_YMIN, G_YMAX = range(13)


def segment_geometry(seg: np.ndarray) -> np.ndarray:
    """Per segment the quantities :func:`wall_contacts` needs (columns ``G_*``), computed once per
    case with the same operations the contact test would repeat for every particle and step."""
    ax, ay, bx, by = seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3]
    tx, ty = bx - ax, by - ay
    length2 = tx * tx + ty * ty
    length = np.sqrt(length2)
    g = np.empty((seg.shape[0], 13))
    g[:, G_BX], g[:, G_BY] = bx, by
    g[:, G_AX], g[:, G_AY], g[:, G_TX], g[:, G_TY], g[:, G_LEN2] = ax, ay, tx, ty, length2
    g[:, G_NX], g[:, G_NY] = -ty / length, tx / length  # left normal: into the fluid
    g[:, G_XMIN], g[:, G_XMAX] = np.minimum(ax, bx), np.maximum(ax, bx)
    g[:, G_YMIN], g[:, G_YMAX] = np.minimum(ay, by), np.maximum(ay, by)
    return np.ascontiguousarray(g)


@particle_loop(fastmath=False)
def wall_contacts(pos, geom, seg_group, reach, count, dist, nx, ny, grp):
    """Fill the contact arrays; ``dist`` is signed (negative: the particle is inside the wall).

    ``geom``: :func:`segment_geometry`. A segment whose bounding box is farther than ``reach`` in x
    or y can give neither a face contact (|distance| < reach) nor a corner (end point nearer than
    reach), so it is skipped before any arithmetic."""
    n = pos.shape[0]
    box = reach * (1.0 + 1e-9)  # a margin far above round-off: only segments clearly out of reach are skipped
    for i in prange(n):
        px, py = pos[i, 0], pos[i, 1]
        m = 0
        best = reach
        bnx, bny, bg = 0.0, 0.0, -1
        for s in range(geom.shape[0]):
            if (px < geom[s, G_XMIN] - box or px > geom[s, G_XMAX] + box
                    or py < geom[s, G_YMIN] - box or py > geom[s, G_YMAX] + box):
                continue
            ax, ay, tx, ty = geom[s, G_AX], geom[s, G_AY], geom[s, G_TX], geom[s, G_TY]
            t = ((px - ax) * tx + (py - ay) * ty) / geom[s, G_LEN2]
            lnx, lny = geom[s, G_NX], geom[s, G_NY]
            if 0.0 <= t <= 1.0:
                sd = (px - ax) * lnx + (py - ay) * lny
                if -0.33 * reach < sd < reach and m < dist.shape[1]:
                    dist[i, m] = sd
                    nx[i, m] = lnx
                    ny[i, m] = lny
                    grp[i, m] = seg_group[s]
                    m += 1
            else:
                ex, ey = (ax, ay) if t < 0.0 else (geom[s, G_BX], geom[s, G_BY])
                dx, dy = px - ex, py - ey
                d = np.sqrt(dx * dx + dy * dy)
                # only the fluid side of the segment's line can see its end as a corner
                if 0.0 < d < best and (dx * lnx + dy * lny) > 0.0:
                    best = d
                    bnx, bny, bg = dx / d, dy / d, seg_group[s]
        if m == 0 and bg >= 0:
            dist[i, 0] = best
            nx[i, 0] = bnx
            ny[i, 0] = bny
            grp[i, 0] = bg
            m = 1
        count[i] = m


@particle_loop(fastmath=False)
def push_out_of_walls(pos, vel, count, dist, nx, ny, min_dist, restitution):
    """Particles closer than ``min_dist`` to a wall (or behind it) go back to ``min_dist``;
    their velocity towards the wall is reflected with the restitution coefficient."""
    n = pos.shape[0]
    for i in prange(n):
        for k in range(count[i]):
            d = dist[i, k]
            if d < min_dist:
                pos[i, 0] += (min_dist - d) * nx[i, k]
                pos[i, 1] += (min_dist - d) * ny[i, k]
                dist[i, k] = min_dist
                un = vel[i, 0] * nx[i, k] + vel[i, 1] * ny[i, k]
                if un < 0.0:
                    vel[i, 0] -= (1.0 + restitution) * un * nx[i, k]
                    vel[i, 1] -= (1.0 + restitution) * un * ny[i, k]


class Walls:
    """All wall segments of a case, with a group id per segment (for load probes)."""

    def __init__(self, segments: np.ndarray, groups: np.ndarray):
        self.seg = np.ascontiguousarray(segments, dtype=float).reshape(-1, 4)
        self.group = np.ascontiguousarray(groups, dtype=np.int64)
        self.geometry = segment_geometry(self.seg)

    @classmethod
    def from_polylines(cls, polylines: list[tuple[list, int]]) -> "Walls":
        segs, groups = [], []
        for points, group in polylines:
            s, g = polyline_segments(points, group)
            segs.append(s)
            groups.append(g)
        return cls(np.concatenate(segs), np.concatenate(groups))


class Contacts:
    """Per-particle wall contact arrays, reused between steps."""

    def __init__(self):
        self.resize(0)

    def resize(self, n: int) -> None:
        self.count = np.zeros(n, np.int64)
        self.dist = np.zeros((n, MAX_CONTACTS))
        self.nx = np.zeros((n, MAX_CONTACTS))
        self.ny = np.zeros((n, MAX_CONTACTS))
        self.grp = np.zeros((n, MAX_CONTACTS), np.int64)
        self.sums = np.zeros((n, WALL_SUMS))

    def update(self, pos: np.ndarray, walls: Walls, reach: float) -> None:
        """Contacts only (cheap); call :meth:`sum_up` before the operators need the wall sums."""
        if self.count.shape[0] != pos.shape[0]:
            self.resize(pos.shape[0])
        if walls.seg.shape[0] == 0:
            self.count[:] = 0
            return
        wall_contacts(pos, walls.geometry, walls.group, reach, self.count, self.dist, self.nx, self.ny, self.grp)

    def sum_up(self, ref, l0: float) -> None:
        wall_sums(self.count, self.dist, self.nx, self.ny, ref.table, 1.0 / ref.table_dx, l0,
                  ref.re_n * l0, ref.re_g * l0, ref.re_lap * l0, self.sums)


# columns of the per-particle wall sums (virtual wall particles j, r_ij = x_j - x_i)
WS_ZN, WS_ZL, WS_HX, WS_HY, WS_GX, WS_GY, WS_MXX, WS_MXY, WS_MYY, WS_ZV, WS_SX, WS_SY = range(12)
WALL_SUMS = 12
# WS_ZV, WS_SX/SY: no-slip terms with the virtual velocity extrapolated linearly to zero
# on the wall, u_w = -u_i (depth of w behind the wall + ... ) / r_iw, i.e. u_w - u_i = u_i (r_ij.n)/r_iw:
# Laplacian sum_w (u_w - u_i) w = -u_i H(r_iw)/r_iw, gradient sum_w (u_w - u_i) r w/r^2 = u_i (M_nn/r_iw) n.
# Both are exact for a linear shear profile that vanishes on the wall.


@jit(inline="always")
def virtual_particle(ix, iy, d, ax, ay, l0):
    """Offset r_ij from a particle at distance d of a wall (inward normal (ax, ay)) to the virtual
    wall particle of lattice column ix (along the wall) and layer iy (0: the first behind it)."""
    tx, ty = -ay, ax
    depth = d + (0.5 + iy) * l0
    return ix * l0 * tx - depth * ax, ix * l0 * ty - depth * ay


@jit(inline="always")
def behind_earlier_wall(i, c, rx, ry, dist, nx, ny):
    """Whether the virtual particle at r_ij of contact c lies behind the line of an earlier contact
    of particle i (an inside corner: that region is already counted by the earlier wall)."""
    for e in range(c):
        if max(dist[i, e], 0.0) + rx * nx[i, e] + ry * ny[i, e] < 0.0:
            return True
    return False


@particle_loop(fastmath=False)
def wall_sums(count, dist, nx, ny, table, inv_dx, l0, re_n, re_g, re_lap, out):
    """Per particle: sum w_n, sum w_lap, sum w_lap r_ij, sum w_g r_ij/r^2, sum w_g r_ij r_ij/r^2
    over the virtual wall particles of all its contacts, and the no-slip sums (WS_ZV, WS_SX, WS_SY;
    their corner overlap is not removed).

    One contact is read from the tables; where a particle has several contacts
    (an inside corner), the virtual particles of a later contact that lie behind
    an earlier contact's wall line are subtracted, so the corner region counts once.
    """
    kmax = int(np.ceil(re_lap / l0)) + 1
    for i in prange(count.shape[0]):
        for c in range(WALL_SUMS):
            out[i, c] = 0.0
        for c in range(count[i]):
            q = max(dist[i, c], 0.0) / l0
            zn = table_value(table, 0, q, inv_dx)
            zl = table_value(table, 1, q, inv_dx)
            h = table_value(table, 2, q, inv_dx) * l0
            g = table_value(table, 3, q, inv_dx) / l0
            mnn = table_value(table, 4, q, inv_dx)
            mtt = table_value(table, 5, q, inv_dx)
            ax, ay = nx[i, c], ny[i, c]
            tx, ty = -ay, ax
            out[i, 0] += zn
            out[i, 1] += zl
            out[i, 2] -= h * ax
            out[i, 3] -= h * ay
            out[i, 4] -= g * ax
            out[i, 5] -= g * ay
            out[i, 6] += mnn * ax * ax + mtt * tx * tx
            out[i, 7] += mnn * ax * ay + mtt * tx * ty
            out[i, 8] += mnn * ay * ay + mtt * ty * ty
            dq = max(q, 0.25)
            out[i, 9] += table_value(table, 2, q, inv_dx) / dq
            out[i, 10] += mnn / (dq * l0) * ax
            out[i, 11] += mnn / (dq * l0) * ay
            if c == 0:
                continue
            d = max(dist[i, c], 0.0)
            for ix in range(-kmax, kmax + 1):
                for iy in range(0, kmax + 1):
                    rx, ry = virtual_particle(ix, iy, d, ax, ay, l0)
                    r = np.sqrt(rx * rx + ry * ry)
                    if r >= re_lap or not behind_earlier_wall(i, c, rx, ry, dist, nx, ny):
                        continue
                    out[i, 0] -= weight(r, re_n)
                    wl = weight(r, re_lap)
                    out[i, 1] -= wl
                    out[i, 2] -= wl * rx
                    out[i, 3] -= wl * ry
                    wg = weight(r, re_g) / (r * r)
                    out[i, 4] -= wg * rx
                    out[i, 5] -= wg * ry
                    out[i, 6] -= wg * rx * rx
                    out[i, 7] -= wg * rx * ry
                    out[i, 8] -= wg * ry * ry
