"""Discrete-element engine: spheres with linear spring-dashpot contacts, Cundall-Strack friction,
rolling resistance, walls, fixed particles, periodic axes, cell lists and velocity Verlet.

It knows no stage, scene or workflow; the granular and sediment stages call it (docs/dem.md).
"""

from dfpipe.dem.contact import Law, make_law
from dfpipe.dem.engine import Simulation, periodic_box, plane
from dfpipe.dem.kernels import Box

__all__ = ["Box", "Law", "Simulation", "make_law", "periodic_box", "plane"]
