"""The discrete-element driver: owns the particle state and calls the kernels.

    sim = Simulation(x, radius, density, law, box=periodic_box(lx=0.1, lz=0.1),
                     walls=[plane((0, 0, 0), (0, 1, 0))], gravity=(g sin th, -g cos th, 0))
    sim.run(10000)                 # steps of dt (default t_c / 50)
    sim.fext[:] = drag(...)        # a caller's per-particle forces (fluid drag), kept until changed

Units: SI (m, kg, s). Axes: x the flow direction, y normal to the base (up), z across; the engine
itself does not care (gravity is a vector, walls are planes, any axis may be periodic).
"""

from __future__ import annotations

import math

import numpy as np

from dfpipe.dem import contact, kernels
from dfpipe.dem.kernels import Box
from dfpipe.errors import InputError, SolverError

SLOTS = 16  # history slots per particle (a sphere among equal ones touches at most 12)
OVERLAP_TOLERANCE = 0.05  # initial overlaps above this fraction of the smaller radius are refused


def periodic_box(lx: float | None = None, ly: float | None = None, lz: float | None = None) -> Box:
    """A Box periodic along the axes given a length (m)."""
    return Box(int(lx is not None), int(ly is not None), int(lz is not None),
               float(lx or 0.0), float(ly or 0.0), float(lz or 0.0))


def plane(point, normal) -> tuple[np.ndarray, np.ndarray]:
    """A wall: the plane through ``point`` with ``normal`` pointing to the particles' side."""
    nrm = np.asarray(normal, dtype=float)
    length = float(np.linalg.norm(nrm))
    if not (np.all(np.isfinite(nrm)) and length > 0):
        raise InputError(f"wall normal must be a finite non-zero vector, got {normal}", key="dem.walls")
    return np.asarray(point, dtype=float), nrm / length


def _finite(name, arr):
    if not np.all(np.isfinite(arr)):
        raise InputError("non-finite values", key=f"dem.{name}")


class Simulation:
    """Spheres, walls, fixed particles and periodic axes; velocity Verlet at a fixed dt.

    fixed: boolean mask; a fixed particle neither moves under forces nor spins (it keeps the
    velocity it was given, zero by default). fext, text: (n, 3) external force and torque per
    particle, added at every force evaluation (a coupled fluid solver writes its drag there).
    """

    def __init__(self, x, radius, density, law: contact.Law, *, box: Box = Box(0, 0, 0, 0.0, 0.0, 0.0),
                 walls=(), gravity=(0.0, -9.81, 0.0), v=None, w=None, fixed=None, dt: float | None = None,
                 dt_fraction: float = contact.DT_FRACTION, overlap_tolerance: float = OVERLAP_TOLERANCE,
                 slots: int = SLOTS):
        x = np.array(x, dtype=float, order="C")
        if x.ndim != 2 or x.shape[1] != 3:
            raise InputError(f"positions must be (n, 3), got {x.shape}", key="dem.positions")
        n = x.shape[0]
        self.n = n
        rad = np.broadcast_to(np.asarray(radius, dtype=float), (n,)).copy()
        rho = np.broadcast_to(np.asarray(density, dtype=float), (n,)).copy()
        for name, arr in (("positions", x), ("radius", rad), ("density", rho)):
            _finite(name, arr)
        if np.any(rad <= 0) or np.any(rho <= 0):
            raise InputError("radius and density must be > 0", key="dem.radius")
        self.v = np.zeros((n, 3)) if v is None else np.array(v, dtype=float, order="C").reshape(n, 3)
        self.w = np.zeros((n, 3)) if w is None else np.array(w, dtype=float, order="C").reshape(n, 3)
        _finite("velocities", self.v)
        _finite("spins", self.w)
        self.fixed = np.zeros(n, dtype=bool) if fixed is None else np.asarray(fixed, dtype=bool).copy()
        self.w[self.fixed] = 0.0
        self.box = box
        for d, (p, length) in enumerate(zip(box[:3], box[3:])):
            if p:
                if not (math.isfinite(length) and length >= 3.0 * 2.0 * rad.max()):
                    raise InputError(f"periodic length {length} on axis {'xyz'[d]} must be >= 3 diameters "
                                     f"(cell list with minimum image)", key="dem.box")
                x[:, d] %= length
        self.x = x
        self.rad = rad
        self.mass = rho * 4.0 / 3.0 * math.pi * rad**3
        self.inertia = 0.4 * self.mass * rad**2
        self.invm = np.where(self.fixed, 0.0, 1.0 / self.mass)
        self.invi = np.where(self.fixed, 0.0, 1.0 / self.inertia)
        self.gravity = np.asarray(gravity, dtype=float).copy()
        _finite("gravity", self.gravity)
        self.law = law
        self.wall_p = np.array([p for p, _ in walls], dtype=float).reshape(-1, 3)
        self.wall_n = np.array([q for _, q in walls], dtype=float).reshape(-1, 3)
        nw = self.wall_p.shape[0]
        free_mass = self.mass[~self.fixed]
        self.m_min = float(free_mass.min()) if free_mass.size else float(self.mass.min())
        self.t_contact = contact.contact_time(law.kn, 0.5 * self.m_min, law.zn)
        self.dt = float(dt_fraction * self.t_contact if dt is None else dt)
        contact.check_time_step(self.dt, law, self.m_min)
        self.cut = 2.0 * float(rad.max())
        self._check_overlaps(overlap_tolerance)
        # state the kernels update
        self.f = np.zeros((n, 3))
        self.t = np.zeros((n, 3))
        self.fext = np.zeros((n, 3))
        self.text = np.zeros((n, 3))
        self.hist_j = np.full((n, slots), -1, dtype=np.int64)
        self.hist_xi = np.zeros((n, slots, 3))
        self.hist_mr = np.zeros((n, slots, 3))
        self.hist_seen = np.zeros((n, slots), dtype=np.int64)
        self.wall_xi = np.zeros((n, nw, 3))
        self.wall_mr = np.zeros((n, nw, 3))
        self.cap = max(8 * n, 64)
        self.grid = np.zeros(kernels.N_GRID)
        self.start = np.zeros(self.cap + 1, dtype=np.int64)
        self.items = np.zeros(n, dtype=np.int64)
        self.cid = np.zeros(n, dtype=np.int64)
        self.diag = np.zeros(kernels.N_DIAG)
        self.rec = np.zeros((n * slots + n * nw, 8))
        self._norec = np.zeros((0, 8))
        self._vp = np.zeros((n, 3))
        self._wp = np.zeros((n, 3))
        self.steps = 0
        self.time = 0.0
        self._evaluate(record=False)

    # -- checks ------------------------------------------------------------------------------
    def _check_overlaps(self, tol):
        """InputError where two particles overlap by more than tol times the smaller radius."""
        x, rad, box = self.x, self.rad, self.box
        grid = np.zeros(kernels.N_GRID)
        start = np.zeros(max(8 * self.n, 64) + 1, dtype=np.int64)
        items = np.zeros(self.n, dtype=np.int64)
        cid = np.zeros(self.n, dtype=np.int64)
        kernels.build_cells(x, self.n, box, self.cut, start.size - 1, grid, start, items, cid)
        worst = kernels.worst_overlap(x, rad, self.n, box, grid, start, items)
        if worst > tol:
            raise InputError(f"initial particles overlap by {worst:.3g} of the smaller radius (tolerance {tol})",
                             key="dem.positions")

    # -- stepping ---------------------------------------------------------------------------
    def _evaluate(self, record: bool):
        """Forces of the current state (dt = 0: the springs do not advance)."""
        self._fext_used = self.fext.copy()
        self._text_used = self.text.copy()
        self._gravity_used = self.gravity.copy()
        kernels.build_cells(self.x, self.n, self.box, self.cut, self.cap, self.grid, self.start, self.items, self.cid)
        kernels.forces(self.x, self.v, self.w, self.f, self.t, self.fext, self.text, self.rad, self.mass, self.inertia,
                       self.invm, self.gravity, self.n, self.box, self.law, 0.0, self.grid, self.start, self.items, self.cid,
                       self.hist_j, self.hist_xi, self.hist_mr, self.hist_seen, self.steps, self.wall_p, self.wall_n,
                       self.wall_xi, self.wall_mr, self.diag, self.rec if record else self._norec)

    def run(self, nsteps: int, record: bool = False) -> None:
        """Advance nsteps steps. record: keep the last step's contacts (``contacts()``).
        SolverError on a non-finite value or full history slots."""
        if nsteps <= 0:
            return
        if not (np.array_equal(self.fext, self._fext_used) and np.array_equal(self.text, self._text_used)
                and np.array_equal(self.gravity, self._gravity_used)):
            self._evaluate(record=False)  # the caller changed the loads: the first half-kick must see them
        done = kernels.run(int(nsteps), self.steps, self.x, self.v, self.w, self.f, self.t, self.fext, self.text,
                           self.rad, self.mass, self.inertia, self.invm, self.invi, self.gravity, self.n, self.box,
                           self.law, self.dt, self.cut, self.cap, self.grid, self.start, self.items, self.cid,
                           self.hist_j, self.hist_xi, self.hist_mr, self.hist_seen, self.wall_p, self.wall_n,
                           self.wall_xi, self.wall_mr, self.diag, self.rec if record else self._norec, self._norec,
                           self._vp, self._wp)
        self._fext_used[...] = self.fext
        self._text_used[...] = self.text
        self._gravity_used[...] = self.gravity
        self.steps += done
        self.time += done * self.dt
        if self.diag[kernels.D_NONFINITE]:
            raise SolverError(f"DEM state went non-finite by step {self.steps} (t = {self.time:.4g} s)")
        if self.diag[kernels.D_OVERFLOW]:
            raise SolverError(f"more than {self.hist_j.shape[1]} contacts on a particle (overlaps too large?)")

    def contacts(self) -> np.ndarray:
        """The contacts recorded by the last ``run(..., record=True)``: rows (i, j, fx, fy, fz, bx, by, bz),
        F the force on i, b the branch vector x_i - x_j (minimum image); a wall q has j = -1 - q and b
        from the contact point to x_i."""
        return self.rec[: int(self.diag[kernels.D_RECORDED])]

    # -- diagnostics --------------------------------------------------------------------------
    @property
    def contact_count(self) -> int:
        return int(self.diag[kernels.D_CONTACTS])

    @property
    def max_overlap(self) -> float:
        """Largest overlap seen so far, as a fraction of the smaller radius."""
        return float(self.diag[kernels.D_OVERLAP])

    def energies(self) -> dict:
        """Translational and rotational kinetic, gravitational (relative to the origin) and elastic
        energy of the last force evaluation (J)."""
        free = ~self.fixed
        m = self.mass[free]
        ek = 0.5 * float(np.sum(m * np.sum(self.v[free] ** 2, axis=1)))
        er = 0.5 * float(np.sum(self.inertia[free] * np.sum(self.w[free] ** 2, axis=1)))
        eg = -float(np.sum(m * (self.x[free] @ self.gravity)))
        return {"kinetic": ek, "rotational": er, "gravity": eg, "elastic": float(self.diag[kernels.D_ELASTIC])}
