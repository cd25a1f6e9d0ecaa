"""Kano's micropolar model of a steady granular flow down an incline (1-D boundary-value problem).

Kano, Shimosaka & Hidaka (1996, J. Soc. Powder Technol. Japan 33, 95-101), as written for flow
down a slope theta by Yokota, Iwai & Naito (2026), eqs. (4)-(7): velocity u(y) along the slope,
spin omega(y) (counter-rotation positive), y normal to the bed from 0 (base) to h (free surface):

    rho du/dt     = C d/dy{ w (2/5 u' + omega/2) } + rho g sin(theta)                        (4)
    rho domega/dt = 5C/(2a^2) { -w (u'/2 + omega) + (a^2/10) d/dy(w omega') }                 (5)
    w = sqrt((u'/2 + omega)^2 + (3/20) u'^2 + (2a^2/5) omega'^2)                             (6)
    C = 2 sqrt(6) mu e T a^3 rho / (15 (r - r0))
        + sqrt(10) T^(3/2) a^3 rho e (1 - e)^2 / (50 (r - r0) (1 + e) sin(zeta))             (7)

Steady state, rho (hence C) uniform. Boundary conditions: rough base u = omega = 0 (Dirichlet,
base of fixed particles); smooth base Navier slip u = l_s d u' (Wang et al. 2025, JFM 1025:A27,
d = 2a) with omega' = 0; free surface u' = -5 omega/4 (zero shear stress) and omega' = 0 (zero
couple stress).

Scaling: with the Bagnold coefficient A = sqrt(rho g sin(theta) / ((3/20)^(3/2) C)) and
y* = y/h, u* = u/(A h^(3/2)), omega* = omega/(A h^(1/2)), the steady problem depends only on
a/h, the base condition and l_s d/h: C, rho, g and theta set the velocity scale and nothing else.
So a stiff C (solid fraction near nu_max, large T) changes no conditioning of the solve; a small
a/h does (the spin layers are ~a/sqrt(10) thick), and the grid follows it (``default_cells``).

Discretisation (vertex-centred finite volumes on a uniform grid of N cells): fluxes
F = w (2/5 u' + omega/2) and G = w omega' at cell faces (u', omega' by differences, omega by the
mean), the spin source at nodes (central differences, one-sided second order at the ends), half
cells at the boundaries carrying the zero-flux conditions (free surface: F = G = 0; smooth base:
G = 0). Summing the u rows gives F(y) = kappa (1 - y*) exactly at every face, kappa = (3/20)^(3/2):
the discrete shear stress is the exact one. w is regularised as sqrt(... + eps^2) with eps = 1e-9
in units of A sqrt(h) (documented; its effect on the stress is O(eps^2)). The 2(N+1) unknowns
(u, omega interleaved) are solved by damped Newton; the Jacobian is exact (complex-step, ten
colours: each row involves nodes i-2..i+2) and banded (scipy.linalg.solve_banded).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import solve_banded

from dfpipe.errors import InputError, SolverError

KAPPA = (3.0 / 20.0) ** 1.5
EPS = 1e-9  # regularisation of w, units of A sqrt(h)


@dataclass(frozen=True)
class Material:
    """Parameters of Kano's stiffness C(rho), eq. (7). SI units.

    a: particle radius (m).
    rho: bulk density of the flowing layer (kg m-3).
    rho_p: density of the particle material (kg m-3); with rho it gives the solid fraction
        nu = rho / rho_p, used only to derive r when r is not given.
    mu: interparticle (dynamic) friction coefficient (-).
    e: coefficient of restitution (-), 0 < e <= 1.
    T: energy ratio E_k / E_r of the fluctuation kinetic energy to the rotational energy of the
        particles (-, dimensionless: C must be kg m-1); a fitted number (Yokota et al. 2026:
        299.4 on the smooth base, 364.4 on the rough base, 96 % quantile of DEM values).
    zeta_deg: angle zeta of eq. (7), entering as 1/sin(zeta) in the collisional term (degrees).
        Its definition is not in the sources read; read here as a mean collision angle,
        default 90 (sin zeta = 1).
    nu_max: maximum (random close) solid fraction (-) used to derive r; default 0.64.
    r: mean centre-to-centre distance of neighbouring particles (m). Default
        2a (nu_max / nu)^(1/3) (a lattice reading: r = r0 at nu = nu_max).
    r0: centre distance at contact (m). Default 2a. r - r0 is the mean gap (Bagnold's linear
        concentration 2a / (r - r0)); C varies as 1 / (r - r0), so the results are very
        sensitive to nu_max when nu is near it.
    """

    a: float
    rho: float
    mu: float
    e: float
    T: float
    rho_p: float = 2650.0
    zeta_deg: float = 90.0
    nu_max: float = 0.64
    r: float | None = None
    r0: float | None = None

    def __post_init__(self):
        for key in ("a", "rho", "mu", "e", "T", "rho_p", "zeta_deg", "nu_max"):
            _finite(getattr(self, key), key)
        for key in ("r", "r0"):
            if getattr(self, key) is not None:
                _finite(getattr(self, key), key)
        for key in ("a", "rho", "rho_p"):
            if getattr(self, key) <= 0.0:
                raise InputError(f"must be > 0, got {getattr(self, key)}", key=key)
        if self.mu < 0.0:
            raise InputError(f"must be >= 0, got {self.mu}", key="mu")
        if not 0.0 < self.e <= 1.0:
            raise InputError(f"restitution must lie in (0, 1], got {self.e}", key="e")
        if self.T <= 0.0:
            raise InputError(f"energy ratio must be > 0, got {self.T}", key="T")
        if not 0.0 < self.zeta_deg <= 90.0:
            raise InputError(f"must lie in (0, 90] degrees, got {self.zeta_deg}", key="zeta_deg")
        if not 0.0 < self.nu_max <= 0.7405:
            raise InputError(f"must lie in (0, 0.7405] (hexagonal packing), got {self.nu_max}", key="nu_max")
        if self.r is None and self.solid_fraction >= self.nu_max:
            raise InputError(f"solid fraction rho/rho_p = {self.solid_fraction:.4g} must be below nu_max = "
                             f"{self.nu_max:.4g} (no gap between particles)", key="rho")
        if self.r0 is not None and self.r0 <= 0.0:
            raise InputError(f"must be > 0, got {self.r0}", key="r0")
        if self.gap <= 0.0:
            raise InputError(f"r - r0 must be > 0, got r = {self.distance:.6g}, r0 = {self.contact_distance:.6g}",
                             key="r")
        if self.mu == 0.0 and self.e == 1.0:
            raise InputError("mu = 0 and e = 1 give C = 0 (no friction, no dissipation)", key="e")

    @property
    def solid_fraction(self) -> float:
        return self.rho / self.rho_p

    @property
    def contact_distance(self) -> float:
        return 2.0 * self.a if self.r0 is None else self.r0

    @property
    def distance(self) -> float:
        if self.r is not None:
            return self.r
        return 2.0 * self.a * (self.nu_max / self.solid_fraction) ** (1.0 / 3.0)

    @property
    def gap(self) -> float:
        """r - r0 (m)."""
        return self.distance - self.contact_distance

    def stiffness_parts(self) -> tuple[float, float]:
        """(frictional, collisional) terms of C, eq. (7) (kg m-1)."""
        base = self.T * self.a**3 * self.rho / self.gap
        fric = 2.0 * math.sqrt(6.0) * self.mu * self.e * base / 15.0
        coll = (math.sqrt(10.0) * math.sqrt(self.T) * base / 50.0 * self.e * (1.0 - self.e) ** 2
                / ((1.0 + self.e) * math.sin(math.radians(self.zeta_deg))))
        return fric, coll

    @property
    def stiffness(self) -> float:
        """C (kg m-1), eq. (7)."""
        return sum(self.stiffness_parts())


def _finite(value, key):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"not a number: {value!r}", key=key) from None
    if not math.isfinite(v):
        raise InputError(f"must be finite, got {v}", key=key)


@dataclass
class Profile:
    """A steady solution. y (m), u (m s-1), omega (s-1) and w (s-1) on the nodes; at the faces
    y_face the shear stress C w (2/5 u' + omega/2) (Pa) and the couple stress (C a^2/10) w omega'
    (Pa m; eq. (5) times 2 rho a^2 / 5 reads (2/5) rho a^2 domega/dt = -C w (u'/2 + omega)
    + d/dy[(C a^2/10) w omega'])."""

    y: np.ndarray
    u: np.ndarray
    omega: np.ndarray
    w: np.ndarray
    y_face: np.ndarray
    shear_stress: np.ndarray
    couple_stress: np.ndarray
    bagnold_coefficient: float  # A (m^-1/2 s^-1)
    stiffness: float  # C (kg m-1)
    base: str
    slip_length: float | None
    iterations: int
    residual: float  # max abs dimensionless residual at the end
    info: dict = field(default_factory=dict)

    @property
    def surface_speed(self) -> float:
        return float(self.u[-1])

    @property
    def base_speed(self) -> float:
        return float(self.u[0])

    @property
    def base_shear_rate(self) -> float:
        """u'(0) by the one-sided second-order difference (s-1)."""
        dy = self.y[1] - self.y[0]
        return float((-3.0 * self.u[0] + 4.0 * self.u[1] - self.u[2]) / (2.0 * dy))


def default_cells(h: float, a: float) -> int:
    """Uniform grid: at least 400 cells and 40 per particle radius (the spin layers are
    ~a/sqrt(10) thick)."""
    return int(max(400, math.ceil(40.0 * h / a)))


class _Problem:
    """Dimensionless residual on the grid (u*, omega* interleaved)."""

    def __init__(self, n: int, a: float, base: str, slip: float):
        self.n, self.a2, self.base, self.slip = n, a * a, base, slip  # a, slip = l_s d: in units of h
        self.dy = 1.0 / n

    def residual(self, x):
        n, dy, a2 = self.n, self.dy, self.a2
        u, om = x[0::2], x[1::2]
        # faces j = 0..n-1 between nodes j and j+1
        du = (u[1:] - u[:-1]) / dy
        omf = 0.5 * (om[1:] + om[:-1])
        dom = (om[1:] - om[:-1]) / dy
        wf = np.sqrt((0.5 * du + omf) ** 2 + 0.15 * du * du + 0.4 * a2 * dom * dom + EPS * EPS)
        flux_f = wf * (0.4 * du + 0.5 * omf)
        flux_g = wf * dom
        # nodes: central differences, one-sided second order at the ends
        dun = np.empty_like(u)
        domn = np.empty_like(om)
        dun[1:-1] = (u[2:] - u[:-2]) / (2.0 * dy)
        domn[1:-1] = (om[2:] - om[:-2]) / (2.0 * dy)
        dun[0] = (-3.0 * u[0] + 4.0 * u[1] - u[2]) / (2.0 * dy)
        dun[-1] = (3.0 * u[-1] - 4.0 * u[-2] + u[-3]) / (2.0 * dy)
        domn[0] = (-3.0 * om[0] + 4.0 * om[1] - om[2]) / (2.0 * dy)
        domn[-1] = (3.0 * om[-1] - 4.0 * om[-2] + om[-3]) / (2.0 * dy)
        if self.base == "smooth":
            domn[0] = 0.0  # the boundary condition itself
        domn[-1] = 0.0
        wn = np.sqrt((0.5 * dun + om) ** 2 + 0.15 * dun * dun + 0.4 * a2 * domn * domn + EPS * EPS)
        src = -wn * (0.5 * dun + om)
        ru = np.empty_like(u)
        ro = np.empty_like(om)
        # u rows: cell balance of eq. (4), dimensionless source kappa; scaled by dy
        ru[1:-1] = flux_f[1:] - flux_f[:-1] + KAPPA * dy
        ru[-1] = -flux_f[-1] + KAPPA * 0.5 * dy  # half cell, zero shear stress at the surface
        # omega rows: eq. (5) over the cell, scaled by dy
        ro[1:-1] = src[1:-1] * dy + 0.1 * a2 * (flux_g[1:] - flux_g[:-1])
        ro[-1] = src[-1] * 0.5 * dy - 0.1 * a2 * flux_g[-1]  # zero couple stress at the surface
        if self.base == "rough":
            ru[0] = u[0]
            ro[0] = om[0]
        else:
            ru[0] = u[0] - self.slip * dun[0]
            ro[0] = src[0] * 0.5 * dy + 0.1 * a2 * flux_g[0]  # omega' = 0 at the base
        r = np.empty_like(x)
        r[0::2], r[1::2] = ru, ro
        return r, (du, omf, dom, wf, flux_f, flux_g, wn)

    def jacobian_banded(self, x):
        """Exact banded Jacobian (5 sub- and super-diagonals) by complex step, ten colours."""
        m = x.size
        ab = np.zeros((11, m))
        hc = 1e-30
        for node0 in range(5):
            for comp in range(2):
                cols = np.arange(2 * node0 + comp, m, 10)
                xc = x.astype(complex)
                xc[cols] += 1j * hc
                d = self.residual(xc)[0].imag / hc
                for off in range(-5, 6):
                    rows = cols + off
                    ok = (rows >= 0) & (rows < m)
                    ab[5 + off, cols[ok]] = d[rows[ok]]
        return ab


def solve(material: Material, h: float, theta_deg: float, base: str = "rough", slip_length: float | None = None,
          g: float = 9.81, cells: int | None = None, tol: float = 1e-12, max_iter: int = 60,
          initial: Profile | None = None) -> Profile:
    """Steady profile of a layer of depth h (m) on a slope theta_deg (degrees).

    base: "rough" (u = omega = 0 at y = 0) or "smooth" (Navier slip u = slip_length d u' with
    d = 2a, and omega' = 0); slip_length: l_s (-, in particle diameters), needed for "smooth".
    cells: grid cells (default ``default_cells``). tol: Newton tolerance on the dimensionless
    update. initial: a previous Profile (any grid) to start from (continuation).
    Raises InputError for non-physical input and SolverError if Newton does not converge.
    """
    if not isinstance(material, Material):
        raise InputError("material must be a micropolar.Material", key="material")
    for key, val in (("h", h), ("theta_deg", theta_deg), ("g", g)):
        _finite(val, key)
    if h <= 0.0:
        raise InputError(f"layer depth must be > 0, got {h}", key="h")
    if not 0.0 < theta_deg < 90.0:
        raise InputError(f"slope must lie in (0, 90) degrees for a flow down it, got {theta_deg}", key="theta_deg")
    if g <= 0.0:
        raise InputError(f"must be > 0, got {g}", key="g")
    if base not in ("rough", "smooth"):
        raise InputError(f"base must be 'rough' or 'smooth', got {base!r}", key="base")
    if base == "smooth":
        if slip_length is None:
            raise InputError("a smooth base needs slip_length l_s (Navier slip u_b = l_s d du/dy)", key="slip_length")
        _finite(slip_length, "slip_length")
        if slip_length < 0.0:
            raise InputError(f"must be >= 0, got {slip_length}", key="slip_length")
    a = material.a
    if a >= h:
        raise InputError(f"particle radius a = {a} must be below the depth h = {h}", key="a")
    n = int(cells) if cells is not None else default_cells(h, a)
    if n < 8:
        raise InputError(f"needs at least 8 cells, got {n}", key="cells")
    c = material.stiffness
    coef = math.sqrt(material.rho * g * math.sin(math.radians(theta_deg)) / (KAPPA * c))
    vs, ws = coef * h**1.5, coef * math.sqrt(h)  # velocity and spin (shear-rate) scales
    slip = 0.0 if base == "rough" else slip_length * 2.0 * a / h
    prob = _Problem(n, a / h, base, slip)
    ys = np.linspace(0.0, 1.0, n + 1)
    x = np.empty(2 * (n + 1))
    if initial is not None:
        x[0::2] = np.interp(ys * h, initial.y, initial.u) / vs
        x[1::2] = np.interp(ys * h, initial.y, initial.omega) / ws
    else:  # Bagnold profile, spin at half the vorticity
        x[0::2] = slip + (2.0 / 3.0) * (1.0 - (1.0 - ys) ** 1.5)
        x[1::2] = -0.5 * np.sqrt(1.0 - ys + 1e-3)
    if base == "rough":
        x[0] = x[1] = 0.0
    r, _ = prob.residual(x)
    rnorm = float(np.max(np.abs(r)))
    it = 0
    floor = 1e-13 / n  # round-off level of the rows (each is scaled by dy)
    for it in range(1, max_iter + 1):
        if rnorm <= floor:
            break
        ab = prob.jacobian_banded(x)
        try:
            dx = solve_banded((5, 5), ab, -r, check_finite=True)
        except (ValueError, np.linalg.LinAlgError) as exc:
            raise SolverError(f"micropolar Newton: singular Jacobian at iteration {it} ({exc})") from exc
        step = float(np.max(np.abs(dx)))
        if step < tol:  # quadratic convergence: this step is below the tolerance, take it and stop
            x = x + dx
            r, _ = prob.residual(x)
            rnorm = float(np.max(np.abs(r)))
            break
        lam = 1.0
        while True:  # damped: accept the first step that lowers the residual
            xt = x + lam * dx
            rt, _ = prob.residual(xt)
            rt_norm = float(np.max(np.abs(rt)))
            if np.isfinite(rt_norm) and (rt_norm < rnorm or rt_norm <= floor):
                break
            lam *= 0.5
            if lam < 1e-6:
                break
        if lam < 1e-6:
            if step < 1e3 * tol:  # at round-off: the residual cannot fall further
                break
            raise SolverError(f"micropolar Newton: no descent at iteration {it} (residual {rnorm:.3g})")
        x, r, rnorm = xt, rt, rt_norm
    else:
        raise SolverError(f"micropolar Newton did not converge in {max_iter} iterations (residual {rnorm:.3g})")
    if not np.all(np.isfinite(x)):
        raise SolverError("micropolar Newton produced non-finite values")
    _, (du, omf, dom, wf, flux_f, flux_g, wn) = prob.residual(x)
    y = ys * h
    return Profile(y=y, u=x[0::2] * vs, omega=x[1::2] * ws, w=wn * ws, y_face=0.5 * (y[1:] + y[:-1]),
                   shear_stress=c * flux_f * ws * ws, couple_stress=c * a * a / 10.0 * flux_g * ws * ws / h,
                   bagnold_coefficient=coef, stiffness=c, base=base,
                   slip_length=None if base == "rough" else float(slip_length), iterations=it, residual=rnorm,
                   info={"cells": n, "a_over_h": a / h})
