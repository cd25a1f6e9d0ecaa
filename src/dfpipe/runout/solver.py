"""Time loop of the shallow-water SPH runout: the ``Runout`` stepper (the physics is in the other
modules, one concern each).

A step, one method per phase: drop particles that left the terrain (outflow) and sort the rest
into cell order (``_outflow_and_sort``) -> sample the bed (re-project velocities), depth and
smoothing-length Newton iteration, earth pressure (``_depth``) -> forces and the CFL time step
(``_forces_and_time_step``) -> entrainment demand, kick with implicit friction (with the evolving
pore pressure: half its step before the kick, half after), entrainment (volume, momentum, bed
lowering, the entrained material's pore pressure) (``_friction_and_entrainment``) -> blow-up guard, peaks, drift
and gauge crossings (``_guards_and_peaks``) -> splitting (``_split``) -> time, rest test and the
output at output times (``_advance``, ``_output``).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from dfpipe import dispatch
from dfpipe.dispatch import jit, particle_loop
from dfpipe.errors import SolverError
from dfpipe.runout import bed, maps, particles, physics, pore_pressure, sph
from dfpipe.runout.particles import AREA, D, DIV, ELL, LAM, LAREA, N_STATE_ROWS, PERP, UX, UY, UZ, VOL, VREF, X, Y
from dfpipe.runout.params import Params, default_spacing


CELL_FACTOR = 1.6  # neighbour-grid cell side / mean smoothing length (measured: 1-2 alike, 0.5 and 4 slower)
MAX_CELLS_PER_PARTICLE = 2.0
FIRST_DEPTH_ITERATIONS = 20  # the first step's depth iteration starts from the seeded depths: converge it


@particle_loop(fastmath=False)
def _speed(ux, uy, uz, n, out):
    for i in nb.prange(n):
        out[i] = math.sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i])


@jit
def _lower_bed(b, elev0, eroded, touched, nt, area):
    nx = b.shape[1]
    for k in range(nt):
        c = touched[k]
        b[c // nx, c % nx] = elev0[c // nx, c % nx] - eroded[c] / area


def _bed_cosine(sv, n, fields, terrain, g):
    """The current bed at the particles (``bed.BedSample``): cos(theta) for the snapshot thickness
    h = d cos(theta), and g_n for the basal pore pressure at the gauges.
    Not taken from the step's buffers: particles split in the last step before an output have
    none there. bed.sample re-projects the velocities it is given, so it gets copies."""
    scratch = np.zeros((5, n))
    out = bed.BedSample(scratch[0], scratch[1], scratch[2], scratch[3], scratch[4], np.zeros(n, dtype=np.int64))
    bed.sample(sv[X, :n], sv[Y, :n], sv[UX, :n].copy(), sv[UY, :n].copy(), sv[UZ, :n].copy(), n, fields,
               terrain, g, out)
    return out


def _rest_reason(outflow: float, on_terrain: float) -> str:
    """stop_reason when the kinetic energy fell below its stop fraction. The energy also falls
    when material flows off the terrain, so a run that lost half or more of it says so (the
    volume that left is outflow_volume in either case)."""
    total = outflow + on_terrain
    frac = outflow / total if total > 0 else 0.0
    if frac >= 0.5:
        return f"most material left the terrain ({100 * frac:.3g} % of the volume); the rest is at rest"
    return "at rest"


def _output_times(end_time: float, interval: float) -> list[float]:
    """0, interval, 2 interval, ... and end_time (if not already on the list)."""
    n_out = int(math.floor(end_time / interval + 1e-9))
    times = [k * interval for k in range(n_out + 1)]
    if times[-1] < end_time - 1e-9:
        times.append(end_time)
    return times


@dataclass
class Grid:
    x: np.ndarray
    y: np.ndarray
    dx: float
    dy: float

    @property
    def shape(self):
        return (len(self.y), len(self.x))


@dataclass
class Record:
    """What the run writes at each output time."""
    time: list = field(default_factory=list)
    depth: list = field(default_factory=list)  # vertical depth (m)
    speed: list = field(default_factory=list)
    flow_volume: list = field(default_factory=list)
    eroded_volume: list = field(default_factory=list)
    outflow_volume: list = field(default_factory=list)
    particles: list = field(default_factory=list)
    kinetic_energy: list = field(default_factory=list)
    gauge_discharge: list = field(default_factory=list)
    pore_pressure: list = field(default_factory=list)  # volume-weighted basal pore pressure (kPa), with gauges
    snapshots: list = field(default_factory=list)
    inflow_volume: list = field(default_factory=list)  # cumulative volume injected by inflow lines


@dataclass
class RunInfo:
    """The run's counters and clocks (runout.nc attributes, benchmarks)."""
    steps: int
    stop_reason: str
    initial_volume: float  # m3, of the seeded particles
    particles_initial: int
    wall_time: float  # s, the whole run
    spacing: float  # m, of the seeding lattice
    # steady-loop clock for throughput figures: the steps after the first (which does the start-up
    # depth iteration), without the output gridding; particle-steps sum the particles of each step
    loop_steps: int
    loop_particle_steps: int
    loop_time: float  # s
    inflow_volume: float = 0.0  # m3 injected by the inflow lines (dfpipe.inflow)
    inflow_hydrograph_volume: float = 0.0  # m3, the sum of their hydrographs' int Q dt


@dataclass
class PeakMaps:
    """Per-cell maxima over every step of the particles in the cell, on the terrain grid (y, x)."""
    flow_thickness: np.ndarray  # m, normal to the bed
    speed: np.ndarray  # m s-1
    pressure: np.ndarray  # kPa, rho u^2
    arrival_time: np.ndarray  # s, NaN where never reached


class Buffers:
    """Particle arrays with spare capacity; two state copies for the cell-order permutation, and
    the kernels' argument records over them (rebuilt when the arrays are replaced)."""

    TEMP = ("b", "bx", "by", "nz", "gn", "h", "k", "pc", "snd", "fx", "fy", "rate", "resid",
            "demand", "xold", "yold", "speed", "omega", "psi", "sxx", "syy", "sxy", "il", "kf", "pf", "qf", "iv",
            "fric", "vol0")

    def __init__(self, cap: int):
        self.cap = cap
        self.state = np.zeros((N_STATE_ROWS, cap))
        self.other = np.zeros((N_STATE_ROWS, cap))
        for name in self.TEMP:
            setattr(self, name, np.zeros(cap))
        self.cell = np.zeros(cap, dtype=np.int64)
        self.cid = np.zeros(cap, dtype=np.int64)
        self.order = np.zeros(cap, dtype=np.int64)
        self.keep = np.zeros(cap, dtype=np.bool_)
        self.acc = np.zeros((cap, 5))  # force-pass accumulators (sph.forces)
        self.cells(1024)
        self._records()

    def cells(self, nc: int) -> None:
        """Room for nc cells (start needs nc + 1)."""
        self.start = np.zeros(nc + 1, dtype=np.int64)
        self.fill = np.zeros(nc, dtype=np.int64)
        for name in ("cmax", "reach"):
            setattr(self, name, np.zeros(nc))
        if hasattr(self, "factors"):
            self.factors = self.factors._replace(reach=self.reach)

    def grow(self, cap: int) -> None:
        old = self.cap
        self.cap = cap
        for name in ("state", "other"):
            a = np.zeros((N_STATE_ROWS, cap))
            a[:, :old] = getattr(self, name)
            setattr(self, name, a)
        for name in self.TEMP + ("cell", "cid", "order", "keep"):
            a = getattr(self, name)
            b = np.zeros(cap, dtype=a.dtype)
            b[:old] = a
            setattr(self, name, b)
        self.acc = np.zeros((cap, 5))  # scratch: nothing to keep
        self._records()

    def swap(self) -> None:
        """The gathered copy becomes the state."""
        self.state, self.other = self.other, self.state
        self.rows, self.rows_other = self.rows_other, self.rows
        self.force_out, self.force_out_other = self.force_out_other, self.force_out

    def _records(self) -> None:
        self.bed_at = bed.BedSample(self.b, self.bx, self.by, self.nz, self.gn, self.cell)
        self.factors = sph.PairFactors(self.il, self.kf, self.pf, self.qf, self.iv, self.reach)
        self.rows, self.rows_other = particles.rows_of(self.state), particles.rows_of(self.other)
        self.force_out, self.force_out_other = (sph.ForceOut(self.fx, self.fy, s[DIV], self.sxx, self.syy, self.sxy)
                                                for s in (self.state, self.other))


@particle_loop(fastmath=False)
def _bounds(x, y, ell, keep, n):
    """Bounding box, sum and maximum of the smoothing lengths and count of the kept particles."""
    xmin, xmax, ymin, ymax, esum, emax, m = np.inf, -np.inf, np.inf, -np.inf, 0.0, 0.0, 0
    for i in nb.prange(n):
        if keep[i]:
            xmin = min(xmin, x[i])
            xmax = max(xmax, x[i])
            ymin = min(ymin, y[i])
            ymax = max(ymax, y[i])
            esum += ell[i]
            emax = max(emax, ell[i])
            m += 1
    return xmin, xmax, ymin, ymax, esum, emax, m


class Runout:
    """One run to end_time or rest: the particle state and buffers, the maps and books it fills,
    its clock and counters. ``run`` steps it (module doc) and returns what it wrote."""

    def __init__(self, grid: Grid, elevation: np.ndarray, valid: np.ndarray, release: np.ndarray,
                 erodible: np.ndarray | None, gauge_mask: np.ndarray | None, gauge_lines: list,
                 p: Params, progress=None, snapshots: bool = False, normal_z: np.ndarray | None = None,
                 inflow=None):
        self.t_wall0 = _time.perf_counter()
        self.inflow, self.in_next, self.injected = inflow, 0, 0.0  # a dfpipe.inflow.InflowPlan
        self.in_left = inflow.particles if inflow is not None else 0  # its particles still to inject
        self.p, self.progress, self.snapshots = p, progress, snapshots
        ny, nx = self.shape = grid.shape
        self.area = grid.dx * grid.dy
        self.terrain = bed.TerrainGrid(float(grid.x[0]), float(grid.y[0]), grid.dx, grid.dy, nx, ny)
        self.fields, self.b = bed.bed_fields(elevation, valid, grid.dx, grid.dy, p.curvature)
        self.elev0 = self.b.copy()
        self.valid_flat = valid.ravel().astype(np.int8)
        self._seed(grid, valid, release, normal_z)
        self.law = physics.BasalLaw(p.model, p.p0, p.p1, p.rho, p.g, p.h_min, *p.extra)
        self.pore_law = pore_pressure.PoreLaw(p.pp_diffusivity, p.pp_fluid_density / p.rho, p.pp_dilatancy, p.h_min)
        self._books(valid, erodible)
        self._gauges(gauge_mask, gauge_lines)
        self.rec = Record()
        self.outflow = 0.0
        self.t, self.step, self.dt = 0.0, 0, 0.0
        self.ke_peak = 0.0
        self.last_out_t = 0.0
        self.last_log = _time.perf_counter()
        self.stop_reason = "end_time"
        self.out_times = _output_times(p.end_time, p.output_interval)
        self.out_idx = 0
        self.first = True
        self.loop_t0, self.loop_rec, self.loop_psteps = None, 0.0, 0

    # -- set-up -------------------------------------------------------------------------------
    def _seed(self, grid: Grid, valid: np.ndarray, release: np.ndarray, normal_z: np.ndarray | None) -> None:
        """Particles on the release, their smoothing lengths, and the rules that depend on them."""
        p = self.p
        nz_cell = 1.0 / np.sqrt(1.0 + self.fields[1] ** 2 + self.fields[2] ** 2)
        if normal_z is not None:
            # The release thickness is measured along the terrain stage's normal, whose slopes at a
            # wall foot come from the floor side; the centred slopes here tilt across the wall, and
            # d = h / nz would pile the mass into the wall cells (26 % of a box on the flume).
            usable = valid & np.isfinite(normal_z) & (normal_z > 0)
            nz_cell = np.where(usable, normal_z, nz_cell)
        inflow = self.inflow
        release_area = float(np.count_nonzero((release > 0) & valid)) * self.area
        spacing = (default_spacing(p, release_area, grid.dx) if release_area > 0 or inflow is None
                   else inflow.spacing)
        px, py, pv, pd = particles.seed(release, valid, nz_cell, grid.x, grid.y, spacing)
        n = px.size
        if n == 0 and inflow is None:
            raise SolverError("no particle seeded: the release has no positive thickness over valid terrain")
        self.n, self.spacing, self.particles_initial = n, spacing, n
        # room for every particle the inflow hydrographs will inject: none is allocated in the loop
        extra = inflow.particles if inflow is not None else 0
        self.buf = Buffers(max(2 * n, n + 4096) + extra)
        s = self.buf.state
        s[X, :n], s[Y, :n], s[VOL, :n], s[D, :n] = px, py, pv, pd
        ell0 = p.smoothing_factor * spacing
        s[ELL, :n] = ell0
        s[AREA, :n] = spacing * spacing
        s[PERP, :n] = spacing
        s[VREF, :n] = pv
        s[LAREA, :n] = -1.0
        s[LAM, :n] = p.pp_initial if p.pp_evolving else p.pp_constant
        self.initial_volume = float(s[VOL, :n].sum())
        self.ell_cap = p.ell_ratio * ell0
        # the split rule's mean volume: the release's, or without one that of the inflow particles
        v_mean = float(pv.mean()) if n else float(inflow.volume.mean())
        self.ell_floor = p.ell_floor_ratio * ell0
        self.wscale = sph.lattice_scale(p.smoothing_factor)
        self.inv_factor2 = 1.0 / (p.smoothing_factor * p.smoothing_factor)  # ell^2 of this: area per particle
        self.split_rule = particles.SplitRule(
            v_split=p.split_volume_ratio, v_mean=v_mean, a_split=p.split_area_ratio * spacing * spacing,
            stretch=p.split_stretch_ratio, v_min=p.min_split_volume_ratio * v_mean,
            inv_factor2=self.inv_factor2, ahead=p.split_ahead_ratio)

    def _books(self, valid: np.ndarray, erodible: np.ndarray | None) -> None:
        """Per-cell erodible volume, erosion and peak maps (flat on the terrain grid)."""
        p = self.p
        ny, nx = self.shape
        self.entrain = erodible is not None and p.bed_tan_phi is not None
        left = ((np.where(valid, erodible, 0.0) * self.area).ravel().astype(np.float64) if self.entrain
                else np.zeros(nx * ny))
        self.bed_strength = physics.BedStrength(left, p.bed_tan_phi, p.bed_cohesion, p.bed_lambda, p.bed_density,
                                                p.beta, p.u_min)
        self.eroded = np.zeros(nx * ny)
        self.touched = np.zeros(nx * ny, dtype=np.int64)
        self.cell_demand = np.zeros(nx * ny)
        self.peaks = maps.Peaks(np.zeros(nx * ny), np.zeros(nx * ny), np.zeros(nx * ny), np.full(nx * ny, np.nan))

    def _gauges(self, gauge_mask: np.ndarray | None, gauge_lines: list) -> None:
        """Gauge segments, the no-split mask next to them, and the crossing volume since the last output."""
        tg = self.terrain
        self.ngauge = len(gauge_lines)
        self.segs = np.array([[g, *a, *b_] for g, line in enumerate(gauge_lines)
                              for a, b_ in zip(line[:-1], line[1:])], dtype=np.float64).reshape(-1, 5)
        if self.ngauge and gauge_mask is None:
            gauge_mask = maps.rasterise_lines(gauge_lines, tg.x0, tg.y0, tg.dx, tg.dy, tg.nx, tg.ny)
        self.cross_mask = np.zeros(tg.nx * tg.ny, dtype=np.int32)
        if self.ngauge:
            from scipy.ndimage import grey_dilation

            self.cross_mask = grey_dilation(gauge_mask.astype(np.int32), size=(3, 3)).ravel()
        self.gauge_flux = np.zeros(max(self.ngauge, 1))

    # -- the loop -----------------------------------------------------------------------------
    def run(self):
        """Step to end_time or rest. Returns (Record, PeakMaps, erosion depth (y, x), RunInfo)."""
        while True:
            if not self.first and self.loop_t0 is None:
                self.loop_t0 = _time.perf_counter()
            if not self._outflow_and_sort():
                wait = self._idle()
                if wait:
                    continue
                if wait is None:
                    self._output()
                break
            self._depth()
            if self.first:
                if self.out_idx == 0:  # (an inflow-only run has written the frames before its first row)
                    self._output()
                    self._log()
                    self.out_idx = 1
                self.first = False
                if self.out_idx >= len(self.out_times):
                    break
            if self.loop_t0 is not None:
                self.loop_psteps += self.n
            hit = self._forces_and_time_step()
            self._friction_and_entrainment()
            self._guards_and_peaks()
            self._split()
            if self._advance(hit):
                break
        return self._finish()

    def _outflow_and_sort(self) -> bool:
        """Drop the particles that left the terrain, size the cell list, permute the state into cell
        order. False when no particle is left."""
        buf, s = self.buf, self.buf.state
        dispatch.use_parallel(self.n, dispatch.RUNOUT_PARALLEL_MIN)
        self.outflow += particles.keep_inside(s[X], s[Y], s[VOL], self.n, self.terrain, self.valid_flat, buf.keep)
        xmin, xmax, ymin, ymax, ellsum, ellmax, m = _bounds(s[X], s[Y], s[ELL], buf.keep, self.n)
        if m == 0:
            self.n = 0
            self.stop_reason = "all material left the terrain"
            return False
        # cells from the mean smoothing length (the search is per particle, sph module doc);
        # coarser where the flow is so spread out that the cells would outnumber the particles
        cs = max(CELL_FACTOR * ellsum / m, math.sqrt((xmax - xmin) * (ymax - ymin) / (MAX_CELLS_PER_PARTICLE * m)))
        ncx = int((xmax - xmin) / cs) + 1
        ncy = int((ymax - ymin) / cs) + 1
        if ncx * ncy > buf.fill.size:
            buf.cells(2 * ncx * ncy)
        self.cells = sph.CellList(xmin, ymin, cs, 1.0 / cs, ncx, ncy, buf.start)
        self.n = sph.cell_sort(s[X], s[Y], self.n, buf.keep, self.cells, buf.cid, buf.order, buf.fill)
        sph.gather(s, buf.other, buf.order, self.n)
        buf.swap()
        # the largest ell grows by at most 10 % a step (as when the cells were 2.2 max ell and
        # ell was held inside them): coarse fronts (AvaFrame case at 3 m) depend on it
        self.ell_lim = min(self.ell_cap, 1.1 * ellmax)
        return True

    def _idle(self):
        """No particle on the terrain, but inflow rows to come: write the (empty) frames of the output
        times up to the next row, jump to it and inject it. True: go on; False: end_time came first
        (its frame is written); None: no inflow left."""
        pl = self.inflow
        if pl is None or self.in_next >= pl.events:
            return None
        t1 = float(pl.time[self.in_next])
        tol = 1e-12 * max(1.0, t1)
        due = self.in_next
        self.stop_reason = "end_time"
        while self.out_idx < len(self.out_times) and self.out_times[self.out_idx] <= t1 + tol:
            self.t = self.out_times[self.out_idx]
            if self.t >= t1 - tol:  # a row due at an output time is in its frame, as in a step
                self._inject()
            self._output()
            self.last_out_t = self.t
            self.out_idx += 1
        if self.out_idx >= len(self.out_times):
            return False
        if self.in_next == due:
            self.t = t1
            self._inject()
        return True

    def _inject(self) -> None:
        """The inflow rows due by time t into the preallocated state (dfpipe.inflow): on their line,
        shifted downstream by the distance they moved since their release time, at their speed
        along the line's normal. In-place NumPy on views, nothing allocated."""
        pl, buf = self.inflow, self.buf
        tol = 1e-12 * max(1.0, abs(self.t))
        ell0 = self.p.smoothing_factor * self.spacing
        while self.in_next < pl.events and pl.time[self.in_next] <= self.t + tol:
            e = self.in_next
            li = int(pl.line[e])
            a, b = int(pl.start[li]), int(pl.start[li + 1])
            m, n = b - a, self.n
            if n + m > buf.cap:  # never: the buffers keep room for every row to come (_split)
                buf.grow(max(2 * buf.cap, n + m + 1024))
            s = buf.state
            u = float(pl.speed[e])
            off = u * max(self.t - float(pl.time[e]), 0.0)
            sl = slice(n, n + m)
            np.multiply(pl.nx[a:b], off, out=s[X, sl])
            s[X, sl] += pl.bx[a:b]
            np.multiply(pl.ny[a:b], off, out=s[Y, sl])
            s[Y, sl] += pl.by[a:b]
            np.multiply(pl.nx[a:b], u, out=s[UX, sl])
            np.multiply(pl.ny[a:b], u, out=s[UY, sl])
            s[UZ, sl] = 0.0  # bed.sample turns the velocity into the bed's tangent plane, keeping |u|
            v = float(pl.volume[e])
            s[VOL, sl] = v
            s[VREF, sl] = v
            s[D, sl] = float(pl.depth[e])
            s[ELL, sl] = ell0
            s[DIV, sl] = 0.0
            s[AREA, sl] = self.spacing * float(pl.width[li])
            s[PERP, sl] = self.spacing
            s[LAREA, sl] = -1.0
            # inflowing material enters with the release's pore-pressure ratio
            s[LAM, sl] = self.p.pp_initial if self.p.pp_evolving else self.p.pp_constant
            self.injected += m * v
            self.in_left -= m
            self.n = n + m
            self.in_next += 1

    def _depth(self) -> None:
        """The bed at the particles, depth and smoothing length, earth-pressure coefficients."""
        p, buf, s, n = self.p, self.buf, self.buf.state, self.n
        bed.sample(s[X], s[Y], s[UX], s[UY], s[UZ], n, self.fields, self.terrain, p.g, buf.bed_at)
        rule = sph.SmoothingRule(p.smoothing_factor, p.ell_by_number, self.ell_lim, self.ell_floor, self.wscale,
                                 FIRST_DEPTH_ITERATIONS if self.first else p.n_iter, p.tol)
        sph.depth_solve(s[X], s[Y], s[VOL], s[D], s[ELL], s[DIV], 0.0 if self.first else self.dt, n, rule, self.cells,
                        buf.resid, buf.omega, buf.psi)
        particles.set_reference_area(s[LAREA], s[ELL], n, self.inv_factor2, self.ell_lim)
        physics.pressure_coefficients(s[D], buf.nz, buf.gn, s[DIV], n, p.k_expand, p.k_compress,
                                      buf.pc, buf.snd, buf.h, buf.k)

    def _forces_and_time_step(self) -> bool:
        """Pressure and viscosity forces, then the time step (CFL and force limit), shortened to end
        on the next output time; True when it does."""
        p, buf, s, n = self.p, self.buf, self.buf.state, self.n
        band = sph.force_setup(s[ELL], s[VOL], buf.pc, buf.omega, buf.psi, self.cells, self.wscale, buf.factors,
                               buf.cmax)
        sph.forces(buf.rows, buf.snd, n, p.alpha, p.ell_by_number, self.cells, buf.factors, band, buf.acc,
                   buf.force_out)
        physics.max_rate(s[UX], s[UY], s[UZ], s[ELL], buf.snd, buf.fx, buf.fy, n, buf.rate)
        rate = float(buf.rate[:n].max())
        self.dt = p.max_dt if rate <= 0 else min(p.cfl / rate, p.max_dt)
        t_next = self.out_times[self.out_idx]
        if self.t + self.dt >= t_next - 1e-9 * max(1.0, t_next):
            self.dt = t_next - self.t
            return True
        return False

    def _friction_and_entrainment(self) -> None:
        """Entrainment demand at the pre-kick speed, the kick with implicit friction, then the
        entrainment itself (volume, momentum, bed lowering)."""
        p, buf, s, n, dt = self.p, self.buf, self.buf.state, self.n, self.dt
        evolving = p.pp_evolving
        if evolving:  # Coulomb on the effective stress of each particle's own ratio
            pore_pressure.friction_factor(s[LAM], n, buf.fric)
        else:  # the constant ratio is in the law's p0
            buf.fric[:n] = 1.0
        if self.entrain:
            physics.entrainment_demand(s[UX], s[UY], s[UZ], s[VOL], buf.h, buf.bed_at, n, dt, self.law,
                                       self.bed_strength, buf.demand, buf.fric)
        if evolving:  # Strang splitting: half the step's pore-pressure change before the kick, half after
            pore_pressure.evolve(s[LAM], buf.h, s[UX], s[UY], s[UZ], n, 0.5 * dt, self.pore_law)
            pore_pressure.friction_factor(s[LAM], n, buf.fric)
        physics.kick(s[UX], s[UY], s[UZ], buf.fx, buf.fy, buf.bed_at, buf.h, n, dt, self.law, buf.fric)
        if evolving:
            pore_pressure.evolve(s[LAM], buf.h, s[UX], s[UY], s[UZ], n, 0.5 * dt, self.pore_law)
        if self.entrain:
            if evolving:
                buf.vol0[:n] = s[VOL, :n]
            nt, _ = physics.apply_entrainment(buf.demand, buf.cell, s[VOL], s[UX], s[UY], s[UZ], n,
                                              self.bed_strength.left, self.eroded, self.touched, self.cell_demand)
            if evolving and nt:
                pore_pressure.mix_entrained(s[LAM], buf.vol0, s[VOL], n, p.pp_entrained)
            if nt:
                _lower_bed(self.b, self.elev0, self.eroded, self.touched, nt, self.area)
                bed.update_cells(self.b, self.fields, self.touched, nt, self.terrain.dx, self.terrain.dy,
                                 p.curvature)

    def _speed_guard_message(self, smax: float) -> str:
        """Why the speed guard tripped: a guard set below flowing speeds, a release so thick that its
        own gravity wave is faster than the guard, or an unstable run."""
        p, n = self.p, self.n
        head = (f"particle speed {smax:.3g} m/s exceeds runout.max_speed ({p.max_speed:g} m/s) at t = {self.t:.3f} s, "
                f"step {self.step}")
        hmax = float(self.buf.h[:n].max()) if n else 0.0
        wave = math.sqrt(9.81 * hmax) if math.isfinite(hmax) and hmax > 0 else 0.0
        if p.max_speed < 1.0:
            return (f"{head}; runout.max_speed is a blow-up guard and {p.max_speed:g} m/s is below any flowing "
                    "speed: set it above the fastest speed the flow can reach (its default)")
        if 2.0 * wave > p.max_speed:
            return (f"{head}; the flow is {hmax:.3g} m thick, whose gravity wave alone travels at {wave:.3g} m/s: "
                    "check the release thickness or volume (in m and m3), or raise runout.max_speed")
        return f"{head}; the run is unstable (lower runout.time.cfl)"

    def _guards_and_peaks(self) -> None:
        """Blow-up guard, peaks at the particles' cells, drift, gauge crossings."""
        p, buf, s, n = self.p, self.buf, self.buf.state, self.n
        _speed(s[UX], s[UY], s[UZ], n, buf.speed)
        smax = float(buf.speed[:n].max())
        if not math.isfinite(smax) or smax > p.max_speed:
            raise SolverError(self._speed_guard_message(smax))
        maps.update_peaks(buf.h, s[UX], s[UY], s[UZ], buf.cell, n, self.t, p.rho, p.arrival_h, self.peaks)
        physics.drift(s[X], s[Y], s[UX], s[UY], n, self.dt, buf.xold, buf.yold)
        if self.ngauge:
            maps.gauge_crossings(buf.xold, buf.yold, s[X], s[Y], s[VOL], buf.cell, n, self.cross_mask, self.segs,
                                 self.gauge_flux)

    def _split(self) -> None:
        """Stretch the Lagrangian areas, split the particles that ask for it (particles.split)."""
        p, buf, n, rule = self.p, self.buf, self.n, self.split_rule
        particles.stretch_area(buf.state[AREA], buf.state[DIV], n, self.dt)
        if not (self.entrain or rule.a_split > 0 or rule.stretch > 0):
            return
        c = particles.count_splits(buf.state, n, rule)
        if c and n < p.max_particles:
            keep = self.in_left  # the room kept for the particles of the inflow rows still to come
            if n + 3 * c + keep > buf.cap:
                buf.grow(max(2 * buf.cap, n + 3 * c + keep + 1024))
            self.n = particles.split(buf.state, n, rule, buf.sxx, buf.syy, buf.sxy, buf.cell, self.cross_mask,
                                     min(p.max_particles, buf.cap - keep))

    def _advance(self, hit: bool) -> bool:
        """Time and step count, progress, the rest test, and the output at output times. True when
        the run ends."""
        p = self.p
        self.t = self.out_times[self.out_idx] if hit else self.t + self.dt
        self.step += 1
        inflowing = self.inflow is not None and self.in_next < self.inflow.events
        if inflowing:
            self._inject()
        if self.step == 1 and self.progress is not None:
            self.progress(dispatch.kernel_report("first time step"))
        if self.step >= p.max_steps:
            raise SolverError(f"runout.time.max_steps ({p.max_steps}) reached at t = {self.t:.3f} s")
        if _time.perf_counter() - self.last_log > p.progress_interval:
            self._log()
            self.last_log = _time.perf_counter()
        s = self.buf.state
        ke = physics.kinetic_energy(s[UX], s[UY], s[UZ], s[VOL], self.n)
        self.ke_peak = max(self.ke_peak, ke)
        at_rest = (p.stop_enabled and self.t >= p.stop_min_time and ke <= p.stop_ratio * self.ke_peak
                   and not inflowing)
        if not (hit or at_rest):
            return False
        t_rec = _time.perf_counter()
        # what left the terrain in this step is outflow at this output time, not the next
        self.outflow += particles.keep_inside(s[X], s[Y], s[VOL], self.n, self.terrain, self.valid_flat,
                                              self.buf.keep)
        self.n = particles.compact(s, self.buf.keep, self.n)
        if self.n == 0:
            self.stop_reason = "all material left the terrain"
        self._output()
        self.loop_rec += _time.perf_counter() - t_rec
        self.last_out_t = self.t
        self.out_idx += 1
        if at_rest or self.n == 0:
            if self.n:
                self.stop_reason = _rest_reason(self.outflow, float(s[VOL, :self.n].sum()))
            return True
        return self.out_idx >= len(self.out_times)

    # -- output -------------------------------------------------------------------------------
    def _output(self) -> None:
        """Append the gridded depth and speed, the series and (if asked for) the particles at time t."""
        p, rec, sv, n, t = self.p, self.rec, self.buf.state, self.n, self.t
        depth = np.zeros(self.shape)
        spw = np.zeros(self.shape)
        speed = self.buf.speed
        _speed(sv[UX], sv[UY], sv[UZ], n, speed)
        maps.to_grid(sv[X], sv[Y], sv[VOL], sv[ELL], speed, n, self.terrain, depth, spw)
        with np.errstate(invalid="ignore", divide="ignore"):
            spd = np.where(depth > 0, spw / np.where(depth > 0, depth, 1.0), 0.0)
        rec.time.append(t)
        rec.depth.append(depth)
        rec.speed.append(spd)
        rec.flow_volume.append(float(sv[VOL, :n].sum()))
        rec.eroded_volume.append(float(self.eroded.sum()))
        rec.outflow_volume.append(self.outflow)
        rec.inflow_volume.append(self.injected)
        rec.particles.append(n)
        rec.kinetic_energy.append(p.rho * physics.kinetic_energy(sv[UX], sv[UY], sv[UZ], sv[VOL], n))
        span = t - self.last_out_t
        rec.gauge_discharge.append(self.gauge_flux[:self.ngauge] / span if span > 0 else np.zeros(self.ngauge))
        self.gauge_flux[:] = 0.0
        if self.ngauge or self.snapshots:
            at = _bed_cosine(sv, n, self.fields, self.terrain, p.g)
        if self.ngauge:  # basal pore pressure p_b = lambda rho g_n h, volume-weighted per cell (kPa)
            pb = np.empty(n)
            pore_pressure.basal_pressure(sv[LAM], sv[D, :n] * at.nz, at.gn, n, p.rho, pb)
            vol_grid, pbw = np.zeros(self.shape), np.zeros(self.shape)
            maps.to_grid(sv[X], sv[Y], sv[VOL], sv[ELL], pb, n, self.terrain, vol_grid, pbw)
            with np.errstate(invalid="ignore", divide="ignore"):
                rec.pore_pressure.append(np.where(vol_grid > 0, pbw / np.where(vol_grid > 0, vol_grid, 1.0), 0.0))
        if self.snapshots:
            rec.snapshots.append({"time": t, "x": sv[X, :n].copy(), "y": sv[Y, :n].copy(),
                                  "ux": sv[UX, :n].copy(), "uy": sv[UY, :n].copy(),
                                  "uz": sv[UZ, :n].copy(), "volume": sv[VOL, :n].copy(),
                                  "thickness": sv[D, :n] * at.nz,
                                  "depth": sv[D, :n].copy(), "pore_pressure_ratio": sv[LAM, :n].copy()})

    def _log(self, final: bool = False) -> None:
        if self.progress is not None:
            sv, n = self.buf.state, self.n
            wall = _time.perf_counter() - self.t_wall0
            t_end = float(self.out_times[-1]) if len(self.out_times) else self.t
            rate = self.loop_psteps / max(wall, 1e-9)
            # the time left at the rate so far (an upper bound when the flow comes to rest before t_end)
            eta = "" if final or self.t <= 0 else f"  ETA {wall * max(t_end - self.t, 0.0) / self.t:.0f} s"
            self.progress(f"t={self.t:8.2f} / {t_end:g} s  steps={self.step:7d}  dt={self.dt:.2e} s  "
                          f"particles={n:8d}  volume={float(sv[VOL, :n].sum()):.6g} m3  "
                          f"eroded={float(self.eroded.sum()):.6g} m3  outflow={self.outflow:.6g} m3  "
                          f"{rate:.3g} particle-steps/s  wall={wall:.1f} s{eta}" + ("  (done)" if final else ""))

    def _finish(self):
        t_end_loop = _time.perf_counter()
        if self.progress is not None and dispatch.unreported():
            self.progress(dispatch.kernel_report("run"))
        self._log(final=True)
        info = RunInfo(steps=self.step, stop_reason=self.stop_reason, initial_volume=self.initial_volume,
                       particles_initial=self.particles_initial, wall_time=_time.perf_counter() - self.t_wall0,
                       spacing=self.spacing, loop_steps=max(self.step - 1, 0), loop_particle_steps=self.loop_psteps,
                       loop_time=(t_end_loop - self.loop_t0 - self.loop_rec) if self.loop_t0 is not None else 0.0,
                       inflow_volume=self.injected,
                       inflow_hydrograph_volume=self.inflow.hydrograph_volume if self.inflow is not None else 0.0)
        peaks = PeakMaps(*(a.reshape(self.shape) for a in self.peaks))
        return self.rec, peaks, (self.eroded / self.area).reshape(self.shape), info


def run(grid: Grid, elevation: np.ndarray, valid: np.ndarray, release: np.ndarray,
        erodible: np.ndarray | None, gauge_mask: np.ndarray | None, gauge_lines: list,
        p: Params, progress=None, snapshots: bool = False, normal_z: np.ndarray | None = None, inflow=None):
    """Run to end_time or rest. Returns (Record, PeakMaps, erosion depth, RunInfo).

    ``normal_z``: the terrain's bed normal (terrain.nc), along which ``release`` is measured; without
    it the seeding takes the normal of the runout's own centred bed slopes. ``inflow``: a
    ``dfpipe.inflow.InflowPlan`` whose rows are injected during the run."""
    return Runout(grid, elevation, valid, release, erodible, gauge_mask, gauge_lines, p, progress,
                  snapshots, normal_z, inflow).run()
