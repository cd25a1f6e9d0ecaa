"""Collision model (Koshizuka lab teaching code): particles closer than d_c approach no further.

For each pair closer than ``dist`` and approaching, particle i receives the impulse
J = (1 + e) m_i m_j/(m_i + m_j) v_n along the pair line, with e the restitution
(collision) coefficient; positions move with the velocity change over dt.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dfpipe.dispatch import particle_loop


@particle_loop(fastmath=False)
def collide(pos, vel, rho, start, nbr, period, dist, restitution, dt, new_vel):
    n = pos.shape[0]
    # most pairs are far apart: skip them on the squared distance (with a margin, so the exact
    # test on the square root below decides every pair near the collision distance)
    d2_skip = dist * dist * (1.0 + 1e-9)
    for i in prange(n):
        ux, uy = vel[i, 0], vel[i, 1]
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            # current separation (the list may be one step old)
            dx = pos[j, 0] - pos[i, 0]
            if period > 0.0:
                dx -= period * np.round(dx / period)
            dy = pos[j, 1] - pos[i, 1]
            d2 = dx * dx + dy * dy
            if d2 >= d2_skip:
                continue
            d = np.sqrt(d2)
            if 0.0 < d < dist:
                ex, ey = dx / d, dy / d
                vn = (vel[i, 0] - vel[j, 0]) * ex + (vel[i, 1] - vel[j, 1]) * ey
                if vn > 0.0:
                    mr = rho[j] / (rho[i] + rho[j])
                    ux -= (1.0 + restitution) * mr * vn * ex
                    uy -= (1.0 + restitution) * mr * vn * ey
        new_vel[i, 0] = ux
        new_vel[i, 1] = uy
    for i in prange(n):
        pos[i, 0] += (new_vel[i, 0] - vel[i, 0]) * dt
        pos[i, 1] += (new_vel[i, 1] - vel[i, 1]) * dt
        vel[i, 0] = new_vel[i, 0]
        vel[i, 1] = new_vel[i, 1]
