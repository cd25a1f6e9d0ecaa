"""Closed forms for the MPS weight w = re/r - 1 on a perfect 2-D square lattice (spacing 1).

Neighbour shells of the square lattice: distance sqrt(k) with multiplicity 4 for k = 1, 2, 4,
9 (axes, diagonals), 8 for k = 5, 10, 13 (knight-type offsets), 4 for k = 8. n0 = sum_shells
count * w(r); lambda = sum count r^2 w / n0. Reference values from the notes (derived there):
re = 2.1: n0 = 6.539697, lambda = 1.388351; re = 3.1: 18.976417, 2.448472; re = 4.0: 35.609223, 3.707100.
Wall weights Z(r_iw) of a virtual lattice under a flat wall (first layer 0.5 below the surface):
re = 2.1: Z(0.25) = 3.444, Z(0.5) = 2.120, Z(1.0) = 0.730, Z(1.5) = 0.050;
re = 3.1: Z(0.25) = 9.428, Z(0.5) = 6.805, Z(1.0) = 3.528, Z(1.5) = 1.548, Z(2.0) = 0.543.
"""

from __future__ import annotations

import math

# (squared distance, multiplicity) of the first lattice shells
SHELLS = ((1, 4), (2, 4), (4, 4), (5, 8), (8, 4), (9, 4), (10, 8), (13, 8))

NOTES_N0_LAMBDA = {2.1: (6.539697, 1.388351), 3.1: (18.976417, 2.448472), 4.0: (35.609223, 3.707100)}
NOTES_WALL_WEIGHT = {
    2.1: {0.25: 3.444, 0.5: 2.120, 1.0: 0.730, 1.5: 0.050},
    3.1: {0.25: 9.428, 0.5: 6.805, 1.0: 3.528, 1.5: 1.548, 2.0: 0.543},
}


def n0_closed_form(re: float) -> float:
    return sum(c * (re / math.sqrt(k) - 1.0) for k, c in SHELLS if math.sqrt(k) < re)


def lambda_closed_form(re: float) -> float:
    s = sum(c * k * (re / math.sqrt(k) - 1.0) for k, c in SHELLS if math.sqrt(k) < re)
    return s / n0_closed_form(re)
