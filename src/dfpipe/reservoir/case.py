"""One reservoir case: build the section from a validated ``reservoir`` block, run the
MPS solver, record the probes and return a CF-style dataset (see docs/reservoir.md)."""

from __future__ import annotations

import logging
import time as _time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from dfpipe import dispatch
from dfpipe.errors import InputError
from dfpipe.reservoir import geometry as geo
from dfpipe.reservoir.inflow import Hydrograph
from dfpipe.reservoir.material import DEBRIS, MAX_CONCENTRATION, WATER, concentration_of, mixture_density
from dfpipe.reservoir.solver import (MPS, NUMERICS, CONSISTENT, CONSISTENT_RELAXATION, STILL_WATER, STILL_WATER_MAX_RELAXATION,
                                     STILL_WATER_RELAXATION, Materials, Settings)
from dfpipe.reservoir.splash import height_above_flow
from dfpipe.variables import Var, array

if TYPE_CHECKING:  # imported in _dataset, after the run: it costs about 0.7 s of a process start
    import xarray as xr

GRAVITY = 9.81  # m s-2, as the solver's default Settings.gravity

log = logging.getLogger("dfpipe.reservoir")
progress = logging.getLogger("dfpipe.progress.reservoir")  # one-line reports the terminal shows too

T, S, P = ("time",), (), ("snapshot", "particle")
# case.nc: every variable, its dims, units and long name (written by _dataset, shown in docs/interfaces.md)
VARIABLES = {
    "horizontal_load": Var(T, "N m-1", "horizontal load on the embankment's upstream face per unit width (downstream +)"),
    "vertical_load": Var(T, "N m-1", "vertical load on the upstream face per unit width (downward +)"),
    "overflow_discharge_water": Var(T, "m2 s-1", "water overflow discharge over the crest per unit width"),
    "overflow_discharge_debris": Var(T, "m2 s-1", "debris overflow discharge over the crest per unit width"),
    "inflow_discharge": Var(T, "m2 s-1", "debris inflow discharge per unit width (inflow source)"),
    "debris_in_basin": Var(T, "m2", "debris area between the slope toe and the crest"),
    "debris_front_x": Var(T, "m", "x of the furthest debris particle"),
    "particles": Var(T, "1", "particles in the section"),
    "height_above_flow": Var(T, "m", "largest free gap between a particle and the flow or ground below it "
                                     "(splash; dfpipe.reservoir.splash)"),
    "inflow_volume": Var(S, "m2", "debris inflow volume per unit width"),
    "overflow_volume": Var(S, "m2", "overflow volume per unit width, water and debris"),
    "overflow_volume_debris": Var(S, "m2", "debris overflow volume per unit width"),
    "overflow_volume_water": Var(S, "m2", "water overflow volume per unit width"),
    "capture_rate": Var(S, "1", "C_cap = 1 - V_ov/V_in (all material)"),
    "capture_rate_debris": Var(S, "1", "C_cap^df = 1 - V_ov^df/V_in"),
    "peak_horizontal_load": Var(S, "N m-1", "peak of the interval-median horizontal load"),
    "peak_vertical_load": Var(S, "N m-1", "peak of the interval-median vertical load"),
    "debris_held_volume": Var(S, "m2", "debris upstream of the crest at the end"),
    "max_height_above_flow": Var(S, "m", "largest height of a particle above the flow below it, over the run (splash)"),
    "debris_density": Var(S, "kg m-3", "debris density"),
    "solid_concentration": Var(S, "1", "debris solid volume concentration C_v"),
    "snapshot_x": Var(P, "m", "particle x"),
    "snapshot_y": Var(P, "m", "particle y"),
    "snapshot_u": Var(P, "m s-1", "particle velocity x"),
    "snapshot_v": Var(P, "m s-1", "particle velocity y"),
    "snapshot_p": Var(P, "Pa", "particle pressure"),
    "snapshot_phase": Var(P, "1", "particle phase (0 water, 1 debris, -1 none)"),
}


@dataclass
class Design:
    """The four design factors of a case (override the block's own values)."""

    tau_b: float
    eta_b: float
    slope_deg: float
    water_level: float
    # factor -> command-line option it came from (its errors name the option, not the scene key)
    origin: dict = field(default_factory=dict)


def design_of(block: dict, tau_b=None, eta_b=None, slope_deg=None, water_level=None) -> Design:
    d = block["debris"]
    return Design(float(d["tau_B"] if tau_b is None else tau_b), float(d["eta_B"] if eta_b is None else eta_b),
                  float(block["slope_deg"] if slope_deg is None else slope_deg),
                  float(block["water_level"] if water_level is None else water_level))


def debris_density(block: dict, tau_b: float, file: str | None) -> tuple[float, float]:
    """(density kg/m3, C_v) from the block: ``density``, or ``C_v``, or the concentration law of tau_B."""
    d = block["debris"]
    rho_w = block["water"]["density"]
    gs = d["G_s"]
    if "density" in d:
        rho = float(d["density"])
        cv = concentration_of(rho, gs, rho_w)
    elif "concentration_law" in d:
        law = d["concentration_law"]
        cv = float(np.log(tau_b / law["alpha"]) / law["beta"])
        rho = mixture_density(cv, gs, rho_w)
    else:
        cv = float(d["C_v"])
        rho = mixture_density(cv, gs, rho_w)
    rho_max = mixture_density(MAX_CONCENTRATION, gs, rho_w)
    if not (rho_w <= rho <= rho_max) or not np.isfinite(rho):
        raise InputError(f"debris density {rho:.1f} kg/m3 (C_v = {cv:.3f}) outside [{rho_w:g}, {rho_max:.1f}] "
                         f"(water to C_v = {MAX_CONCENTRATION} with G_s = {gs:g})", file=file, key="reservoir.debris")
    return rho, cv


def check_design(block: dict, design: Design, file: str | None) -> None:
    g = block["geometry"]

    def key(factor, scene_key):
        return design.origin.get(factor, scene_key)

    for factor in ("tau_b", "eta_b", "slope_deg", "water_level"):
        if not np.isfinite(getattr(design, factor)):
            raise InputError(f"must be a finite number, got {getattr(design, factor)}", file=file,
                             key=key(factor, f"reservoir.{factor}"))
    if design.water_level < 0 or design.water_level > g["crest_height"]:
        raise InputError(f"water level {design.water_level:g} m outside [0, crest height {g['crest_height']:g} m]",
                         file=file, key=key("water_level", "reservoir.water_level"))
    if not 0 <= design.slope_deg < 60:
        raise InputError(f"slope {design.slope_deg:g} deg outside [0, 60)", file=file,
                         key=key("slope_deg", "reservoir.slope_deg"))
    if design.tau_b < 0:
        raise InputError(f"tau_B must be >= 0, got {design.tau_b:g}", file=file,
                         key=key("tau_b", "reservoir.debris.tau_B"))
    if design.eta_b <= 0:
        raise InputError(f"eta_B must be > 0, got {design.eta_b:g}", file=file,
                         key=key("eta_b", "reservoir.debris.eta_B"))
    l0 = block["numerics"]["l0"]
    if g["crest_width"] < 2 * l0:
        raise InputError(f"crest width must be at least 2 l0 = {2 * l0:g} m", file=file, key="reservoir.geometry.crest_width")


def speed_scale(block: dict, sec: geo.Section, hydrograph: Hydrograph | None = None) -> float:
    """Largest speed a case can reach (m/s): ``sqrt(U_in^2 + 2 g H)``.

    H is the drop from the top of the slope, plus the debris block's thickness or the crest
    height (whichever is larger), to the basin floor; U_in the largest inflow speed of the
    hydrograph (0 for a block source). It caps the time step at ``courant l0 / speed_scale``
    from the first step on, when nothing moves yet (docs/reservoir.md, "Time step").
    """
    src = block["source"]
    extra = max(float(src.get("block_thickness", 0.0)) if src["type"] == "block" else 0.0, sec.crest_height)
    height = sec.slope_top_y + extra
    u_in = float(np.max(hydrograph.speed)) if hydrograph is not None and hydrograph.speed.size else 0.0
    return float(np.sqrt(u_in**2 + 2.0 * GRAVITY * height))


# Peak memory per MPS particle (dfpipe.limits): neighbour lists, the pressure and viscosity
# matrices and their multigrid hierarchy; rss grew by 1.5 kB per particle from 326 to 23,413
# particles (two steps), rounded up with room for the neighbour counts of a moving flow. The
# starting lattice's wall-distance test per lattice point; a snapshot per particle (float32
# x, y, u, v, p, int8 phase, and the float64 copies kept while the run goes).
BYTES_PER_PARTICLE = 4096
BYTES_PER_LATTICE_POINT = 400
BYTES_PER_SNAPSHOT_PARTICLE = 72


def check_sizes(block: dict, design: Design, file: str | None) -> None:
    """Size guards before the section's particles are laid out: particles and snapshots."""
    from dfpipe.limits import check_memory

    g, n, src = block["geometry"], block["numerics"], block["source"]
    l0 = n["l0"]
    sec_x = g["slope_length"] + g["basin_length"] + g["upstream_face_slope"] * g["crest_height"]
    lattice = (sec_x / l0 + 1.0) * (design.water_level / l0 + 1.0)
    water = lattice  # at most the lattice
    debris = src["block_area"] / l0**2 if src["type"] == "block" else 0.0
    count = water + debris
    check_memory(count * BYTES_PER_PARTICLE + lattice * BYTES_PER_LATTICE_POINT,
                 f"about {count:.3g} MPS particles at l0 = {l0:g} m", file, "reservoir.numerics.l0")
    snaps = n["end_time"] / n["snapshot_interval"] + 2.0
    check_memory(snaps * count * BYTES_PER_SNAPSHOT_PARTICLE,
                 f"{snaps:.3g} snapshots (end_time {n['end_time']:g} s / snapshot_interval "
                 f"{n['snapshot_interval']:g} s) of about {count:.3g} particles", file,
                 "reservoir.numerics.snapshot_interval")


def check_inflow_arrives(hydrograph: Hydrograph, end_time: float, l0: float, file: str | None) -> None:
    """An inflow that delivers less than half a particle (l0^2/2) before ``end_time`` has no capture
    rate (C_cap = 1 - V_ov/V_in with V_in = 0): an input error naming the runout file and its gauge."""
    v = hydrograph.volume(until=end_time)
    if not v >= 0.5 * l0 * l0:
        where = f"gauge '{hydrograph.gauge}'" if hydrograph.gauge else "the inflow hydrograph"
        raise InputError(f"debris never arrives: {where} delivers {v:.3g} m2 per unit width before end_time "
                         f"{end_time:g} s (less than half a particle, l0^2/2 = {0.5 * l0 * l0:.3g} m2), so there is "
                         f"no capture rate", file=hydrograph.file or file, key="gauge_discharge")


def settings_of(block: dict, speed: float = 0.0) -> Settings:
    """The solver settings of a validated block: its ``numerics`` values (solver.NUMERICS), the fields of
    its ``pressure_scheme`` (solver.STILL_WATER for still_water) and ``speed``."""
    n = block["numerics"]
    scheme = STILL_WATER if n.get("pressure_scheme") == "still_water" else {}
    values = {name: n[key] for name, key in NUMERICS.items()}
    if n.get("pressure_scheme") == "consistent":
        scheme = CONSISTENT
        values["density_relaxation"] = CONSISTENT_RELAXATION
    elif scheme and n["density_relaxation"] > STILL_WATER_MAX_RELAXATION:
        log.warning("numerics.pressure_scheme still_water with density_relaxation %g: above %g a still tank's "
                    "interior mode grows (docs/reservoir.md, Still water; %g tested)", n["density_relaxation"],
                    STILL_WATER_MAX_RELAXATION, STILL_WATER_RELAXATION)
    return Settings(l0=n["l0"], speed_scale=speed, **{**values, **scheme})


class Probes:
    """Interval loads (median of the steps) and discharges (mean), crossing counters, snapshots.

    Series rows fall at ``k output_interval`` and snapshots at ``k snapshot_interval`` (k = 0, 1, ...;
    computed as products, not sums), both up to ``end_time``, plus one of each at ``end_time`` when it
    is not on the grid. ``next_time`` is the next of those instants: the driver's steps land on it.
    """

    def __init__(self, sec: geo.Section, l0: float, interval: float, snap_interval: float,
                 end_time: float = np.inf):
        self.sec, self.l0, self.interval, self.snap_interval = sec, l0, interval, snap_interval
        self.end_time = end_time
        # instants closer than this are one instant (0.1 * 3 and 0.3 differ by one rounding)
        self.tol = 1e-9 * min(interval, snap_interval)
        self.rows: list[dict] = []
        self.snaps: list[tuple] = []
        self.over = {WATER: 0, DEBRIS: 0}
        self.injected = 0
        self._loads: list[np.ndarray] = []
        self._acc_t = 0.0
        self._last = {"over_w": 0, "over_d": 0, "inj": 0}
        self._k_out = 1
        self._k_snap = 0

    def next_time(self) -> float:
        return min(self._k_out * self.interval, self._k_snap * self.snap_interval, self.end_time)

    def record_step(self, m: MPS, dt: float) -> None:
        self._loads.append(m.load.sum(axis=0))
        self._acc_t += dt

    def crossed(self, m: MPS, crossed: np.ndarray) -> None:
        for ph in (WATER, DEBRIS):
            self.over[ph] += int(np.count_nonzero(crossed & (m.phase == ph)))

    def maybe_output(self, m: MPS, force: bool = False) -> None:
        t = m.time
        if t + self.tol >= self._k_snap * self.snap_interval or (force and self.snaps and self.snaps[-1][0] < t):
            self.snaps.append((t, m.pos.copy(), m.vel.copy(), m.p.copy(), m.phase.copy()))
            while self._k_snap * self.snap_interval <= t + self.tol:
                self._k_snap += 1
        if (not force and t + self.tol < self._k_out * self.interval) or (force and self._acc_t == 0.0 and self.rows):
            return
        span = max(self._acc_t, 1e-12)
        # median over the interval's steps: single-step MPS pressure spikes (a squeezed particle)
        # would otherwise dominate the peak load
        f = np.median(np.array(self._loads), axis=0) if self._loads else np.zeros(2)
        a = self.l0**2
        dw = (self.over[WATER] - self._last["over_w"]) * a
        dd = (self.over[DEBRIS] - self._last["over_d"]) * a
        di = (self.injected - self._last["inj"]) * a
        held = np.count_nonzero((m.phase == DEBRIS) & (m.pos[:, 0] > self.sec.slope_toe_x)
                                & (m.pos[:, 0] < self.sec.crest_downstream_x)) * a
        front = float(m.pos[m.phase == DEBRIS, 0].max()) if np.any(m.phase == DEBRIS) else np.nan
        self.rows.append(dict(time=m.time, horizontal_load=f[0], vertical_load=-f[1],
                              overflow_discharge_water=dw / span, overflow_discharge_debris=dd / span,
                              inflow_discharge=di / span, debris_in_basin=held, debris_front_x=front,
                              particles=m.pos.shape[0],
                              height_above_flow=height_above_flow(m.pos, self.l0, self.sec.walls.seg)))
        self._last = {"over_w": self.over[WATER], "over_d": self.over[DEBRIS], "inj": self.injected}
        self._loads = []
        self._acc_t = 0.0
        while self._k_out * self.interval <= t + self.tol:
            self._k_out += 1


def initial_particles(block: dict, sec: geo.Section, design: Design, l0: float):
    src = block["source"]
    debris = np.zeros((0, 2))
    if src["type"] == "block":
        thick = src["block_thickness"]
        length = src["block_area"] / thick
        if length > 0.9 * block["geometry"]["slope_length"]:
            raise InputError(f"debris block {length:.2f} m long does not fit on the slope", key="reservoir.source")
        debris = geo.block_particles(sec, 0.5 * l0, length, thick, l0)
    su = block["geometry"]["upstream_face_slope"]
    water = geo.remove_overlaps(geo.water_particles(sec, design.water_level, su, l0), debris, l0)
    pos = np.concatenate([water, debris])
    phase = np.r_[np.full(len(water), WATER), np.full(len(debris), DEBRIS)].astype(np.int64)
    return pos, phase


def run_case(block: dict, design: Design, hydrograph: Hydrograph | None = None, file: str | None = None,
             progress_every: float = 10.0) -> xr.Dataset:
    """Run one case; ``block`` is the validated scene block (defaults filled)."""
    check_design(block, design, file)
    check_sizes(block, design, file)
    rho_d, cv = debris_density(block, design.tau_b, file)
    n = block["numerics"]
    l0 = n["l0"]
    sec = geo.build_section(block["geometry"], design.slope_deg)
    pos, phase = initial_particles(block, sec, design, l0)
    inflow = block["source"]["type"] == "inflow"
    if inflow and hydrograph is None:
        raise InputError("source type 'inflow' needs the runout hydrograph (--inflow RUNOUT.nc)",
                         file=file, key="reservoir.source")
    if inflow:
        check_inflow_arrives(hydrograph, n["end_time"], l0, file)
    w = block["water"]
    mats = Materials(np.array([w["density"], rho_d]), np.array([w["viscosity"], design.eta_b]),
                     np.array([0.0, design.tau_b]))
    speed = speed_scale(block, sec, hydrograph if inflow else None)
    m = MPS(settings_of(block, speed), mats, sec.walls, pos, np.zeros_like(pos), phase, load_group=geo.UPSTREAM_FACE)
    initial_debris = int(np.count_nonzero(phase == DEBRIS))
    t_end = n["end_time"]
    probes = Probes(sec, l0, n["output_interval"], n["snapshot_interval"], t_end)
    probes.maybe_output(m)
    wall0 = _time.perf_counter()
    last_log = wall0
    advected = 0.0
    target = 0.0
    log.info("reservoir case tau_B=%g Pa eta_B=%g Pa s slope=%g deg h=%g m: %d particles, l0=%g m, to t=%g s",
             design.tau_b, design.eta_b, design.slope_deg, design.water_level, len(pos), l0, t_end)
    while m.time < t_end:
        info = m.step(probes.next_time())  # lands on each output time and on end_time
        if m.counters.steps == 1:
            log.info("%s", dispatch.kernel_report("first time step"))
        probes.record_step(m, info.dt)
        # crest crossings are counted once, then the particle is gone from the reservoir's books
        beyond = m.pos[:, 0] > sec.crest_downstream_x
        if np.any(beyond):
            probes.crossed(m, beyond)
            m.keep(~beyond)
        if inflow:
            q, h, u = hydrograph.at(m.time)
            target += q * info.dt
            if q > 0 and u > 0:
                advected += u * info.dt
                owed = target - probes.injected * l0 * l0
                if advected >= l0 and owed > 0.5 * l0 * l0:
                    advected -= l0
                    # columns at the inflow speed; their height follows the volume still owed, so the
                    # injected volume tracks the integral of q (a thickness below l0 is not resolvable)
                    layers = max(1, int(round(owed / (l0 * l0))))
                    col = geo.inlet_column(sec, layers, l0)
                    m.add(col, np.tile(u * sec.slope_dir, (layers, 1)), np.full(layers, DEBRIS, np.int64))
                    probes.injected += layers
        probes.maybe_output(m)
        now = _time.perf_counter()
        if now - last_log > progress_every:
            last_log = now
            elapsed = now - wall0
            eta = elapsed * (t_end - m.time) / m.time if m.time > 0 else float("nan")
            progress.info("t=%.3f / %.3f s  step %d  %d particles  dt=%.2e s  CG %d/%d it  %.3g particle-steps/s  "
                          "ETA %.0f s", m.time, t_end, m.counters.steps, m.pos.shape[0], info.dt,
                          info.pressure_iterations, info.viscosity_iterations,
                          m.counters.particle_steps / max(elapsed, 1e-9), eta)
    probes.maybe_output(m, force=True)
    wall = _time.perf_counter() - wall0
    if dispatch.unreported():
        log.info("%s", dispatch.kernel_report("run"))
    log.info("done: %d steps in %.1f s (%.3g particle-steps/s)", m.counters.steps, wall,
             m.counters.particle_steps / max(wall, 1e-9))
    return _dataset(block, design, sec, m, probes, initial_debris, len(pos), rho_d, cv, wall)


def _dataset(block, design, sec, m, probes, initial_debris, initial_total, rho_d, cv, wall) -> xr.Dataset:
    l0 = block["numerics"]["l0"]
    a = l0 * l0
    rows = probes.rows
    t = np.array([r["time"] for r in rows])
    series = {k: np.array([r[k] for r in rows], float) for k in rows[0] if k != "time"}
    v_in = (initial_debris + probes.injected) * a
    v_w = probes.over[WATER] * a
    v_d = probes.over[DEBRIS] * a
    if not v_in > 0:  # run_case checks the hydrograph first; this guards the capture rates themselves
        raise InputError("no debris entered the section (inflow volume 0): the capture rate is undefined",
                         key="reservoir.source")
    cap = 1.0 - (v_w + v_d) / v_in
    cap_d = 1.0 - v_d / v_in
    import xarray as xr

    ds = xr.Dataset(coords={"time": ("time", t)})
    for k, v in series.items():
        ds[k] = array(VARIABLES, k, v)
    scalars = dict(
        inflow_volume=v_in, overflow_volume=v_w + v_d, overflow_volume_debris=v_d, overflow_volume_water=v_w,
        capture_rate=cap, capture_rate_debris=cap_d,
        peak_horizontal_load=float(np.nanmax(series["horizontal_load"])),
        peak_vertical_load=float(np.nanmax(series["vertical_load"])),
        debris_held_volume=float(np.count_nonzero((m.phase == DEBRIS) & (m.pos[:, 0] < sec.crest_downstream_x)) * a),
        max_height_above_flow=float(np.nanmax(series["height_above_flow"])),
        debris_density=rho_d, solid_concentration=cv,
    )
    for k, v in scalars.items():
        ds[k] = array(VARIABLES, k, float(v))
    _snapshots(ds, probes.snaps)
    c = m.counters
    ds.attrs.update(
        tau_B=design.tau_b, eta_B=design.eta_b, slope_deg=design.slope_deg, water_level=design.water_level,
        l0=l0, **_discretisation_attrs(l0), dt=block["numerics"]["dt"], particles=int(initial_total + probes.injected),
        steps=c.steps, wall_time=wall, particle_steps_per_second=c.particle_steps / max(wall, 1e-9),
        mean_pressure_iterations=c.pressure_iterations / max(c.steps, 1),
        implicit_viscosity_steps=c.implicit_steps, limited_corrections=c.limited_corrections,
        crest_height=sec.crest_height,
        crest_x=sec.crest_downstream_x, source=block["source"]["type"],
        pressure_scheme=block["numerics"].get("pressure_scheme", "standard"),
        density_relaxation=block["numerics"]["density_relaxation"],
        regularisation=f"Papanastasiou m = {block['numerics']['regularisation']} s; gammadot = sqrt(2 D:D)",
        title="dfpipe reservoir case (2-D MPS, per unit width)", Conventions="CF-1.8",
    )
    return ds


def _l0_table(name: str, l0: float) -> dict:
    """The row for ``l0`` of a per-l0 table the benchmarks write into the package (``name`` in
    src/dfpipe/reservoir/); empty where that l0 is not in it or the table is missing."""
    from importlib import resources

    import yaml

    try:
        table = yaml.safe_load(resources.files("dfpipe.reservoir").joinpath(name).read_text())
    except (FileNotFoundError, OSError):
        return {}
    for key, row in ((table or {}).get("l0") or {}).items():
        if np.isclose(float(key), l0, rtol=1e-9, atol=0.0):
            return {k: (int(v) if k in ("cases", "members") else float(v)) for k, v in row.items()}
    return {}


def discretisation_error(l0: float) -> dict:
    """Estimated discretisation error of the capture rates (absolute) and peak loads (relative) at
    ``l0``, from the table the convergence study writes (src/dfpipe/reservoir/discretisation_error.yaml,
    benchmarks/reservoir_convergence.py); empty where that l0 was not studied."""
    return _l0_table("discretisation_error.yaml", l0)


def run_scatter(l0: float) -> dict:
    """Run-to-run scatter (standard deviation over runs whose time step differs by 0.1 %) of the
    capture rates (absolute) and peak loads (relative) at ``l0``: the largest over the cases, and
    ``<output>_median``, from src/dfpipe/reservoir/run_scatter.yaml (benchmarks/reservoir_run_scatter.py);
    empty where that l0 was not studied."""
    return _l0_table("run_scatter.yaml", l0)


ERROR_OUTPUTS = ("capture_rate", "capture_rate_debris", "peak_horizontal_load", "peak_vertical_load")


def _discretisation_attrs(l0: float) -> dict:
    err = discretisation_error(l0)
    if not err:
        out = {"discretisation_error": f"not estimated at l0 = {l0:g} m (see benchmarks/reservoir_convergence.py)"}
    else:
        out = {"discretisation_error": f"largest over {err['cases']} convergence-study cases at l0 = {l0:g} m "
                                       "(Richardson estimate; capture rates absolute, loads relative)"}
    for k in ERROR_OUTPUTS:
        if k in err:
            out[f"{k}_discretisation_error"] = err[k]  # the names the capture stage reads
    sc = run_scatter(l0)
    if not sc:
        out["run_scatter"] = f"not measured at l0 = {l0:g} m (see benchmarks/reservoir_run_scatter.py)"
        return out
    out["run_scatter"] = (f"largest standard deviation over {sc['cases']} cases of {sc['members']} runs each at "
                          f"l0 = {l0:g} m whose time step differs by 0.1 % (chaotic growth of a tiny "
                          "perturbation; capture rates absolute, loads relative)")
    for k in ERROR_OUTPUTS:
        if k in sc:
            out[f"{k}_run_scatter"] = sc[k]
    return out


def _snapshots(ds: xr.Dataset, snaps: list) -> None:
    if not snaps:
        return
    nmax = max(s[1].shape[0] for s in snaps)
    ns = len(snaps)
    arr = {k: np.full((ns, nmax), np.nan, np.float32) for k in ("x", "y", "u", "v", "p")}
    ph = np.full((ns, nmax), -1, np.int8)
    for k, (t, pos, vel, p, phase) in enumerate(snaps):
        n = pos.shape[0]
        arr["x"][k, :n], arr["y"][k, :n] = pos[:, 0], pos[:, 1]
        arr["u"][k, :n], arr["v"][k, :n] = vel[:, 0], vel[:, 1]
        arr["p"][k, :n] = p
        ph[k, :n] = phase
    ds.coords["snapshot_time"] = ("snapshot", np.array([s[0] for s in snaps]), {"units": "s", "long_name": "snapshot time"})
    for k in ("x", "y", "u", "v", "p"):
        ds[f"snapshot_{k}"] = array(VARIABLES, f"snapshot_{k}", arr[k])
    ds["snapshot_phase"] = array(VARIABLES, "snapshot_phase", ph)
