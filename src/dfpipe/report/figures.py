"""Matplotlib figures of the report, each returned as PNG bytes (Agg backend).

Functions take arrays and labels, never file names, so the sections decide what
is shown and these only draw it. Maps are north-up with cell-centre
coordinates ``x`` ascending and ``y`` descending (row 0 north), as in the contract.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

DPI = 90


def png_bytes(fig, name: str = "") -> bytes:
    """The figure as PNG bytes, after the layout check (overlapping labels, axes without tick labels)."""
    from dfpipe.report import layout

    layout.problems(fig, name or (fig._suptitle.get_text() if fig._suptitle is not None else ""))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


UNITS = {"m3 s-1": "m³/s", "m2 s-1": "m²/s", "m s-1": "m/s", "m s-2": "m/s²", "m3": "m³", "m2": "m²",
         "kg m-3": "kg/m³", "N m-1": "N/m", "degree": "°", "degrees": "°"}


def unit(text: str) -> str:
    """A CF unit string as a reader writes it (m3 s-1 → m³/s)."""
    return UNITS.get(str(text).strip(), str(text).strip())


def hillshade(elevation: np.ndarray, dx: float, dy: float, azimuth_deg: float = 315.0,
              altitude_deg: float = 45.0) -> np.ndarray:
    """Lambertian shading n·L in [0, 1]; light from ``azimuth`` (clockwise from north).

    ``dy`` is the (positive) row spacing; rows run north to south, so the
    northward gradient is minus the row gradient. NaN stays NaN (masked cells).
    """
    z = np.asarray(elevation, dtype=float)
    if z.shape[0] < 2 or z.shape[1] < 2:
        return np.ones_like(z)
    dz_drow, dz_dx = np.gradient(z, dy, dx)
    dz_dnorth = -dz_drow
    az, alt = np.radians(azimuth_deg), np.radians(altitude_deg)
    light = np.array([np.sin(az) * np.cos(alt), np.cos(az) * np.cos(alt), np.sin(alt)])
    norm = np.sqrt(dz_dx**2 + dz_dnorth**2 + 1.0)
    shade = (-dz_dx * light[0] - dz_dnorth * light[1] + light[2]) / norm
    return np.clip(shade, 0.0, 1.0)


def extent_of(x: np.ndarray, y: np.ndarray) -> list[float]:
    dx = abs(float(x[1] - x[0])) if len(x) > 1 else 1.0
    dy = abs(float(y[0] - y[1])) if len(y) > 1 else dx
    return [float(x.min()) - dx / 2, float(x.max()) + dx / 2, float(y.min()) - dy / 2, float(y.max()) + dy / 2]


def contours(ax, x, y, elevation, labels: bool) -> float | None:
    """Thin elevation contour lines at a round interval (about ten levels) so the hillshade reads as relief;
    returns the interval (m), or None where nothing was drawn."""
    if elevation is None or not np.isfinite(elevation).any() or np.nanmax(elevation) == np.nanmin(elevation):
        return None
    lo, hi = float(np.nanmin(elevation)), float(np.nanmax(elevation))
    levels = matplotlib.ticker.MaxNLocator(10).tick_values(lo, hi)
    levels = levels[(levels > lo) & (levels < hi)]
    if len(levels) == 0 or len(x) < 2 or len(y) < 2:
        return None
    cs = ax.contour(x, y, elevation, levels=levels, colors="k", linewidths=0.4, alpha=0.6)
    if labels:
        ax.clabel(cs, fontsize=6, fmt="%.0f m" if hi - lo > 20 else "%.3g m")
    return float(levels[1] - levels[0]) if len(levels) > 1 else None


def time_series(time: np.ndarray, series: list[tuple[str, np.ndarray]], ylabel: str, title: str,
                xlabel: str = "time since release t (s)") -> bytes:
    fig, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    for label, values in series:
        ax.plot(time, values, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if series:
        ax.legend(fontsize=8)
    return png_bytes(fig, title)


def panels(time: np.ndarray, panels_: list[tuple[str, list[tuple[str, np.ndarray]]]], title: str,
           xlabel: str = "time since release t (s)") -> bytes:
    """Stacked time-series panels sharing the time axis: ``[(ylabel, [(label, values)])]``."""
    n = len(panels_)
    fig, axes = plt.subplots(n, 1, figsize=(7, 2.4 * n + 0.6), sharex=True, squeeze=False, layout="constrained")
    for ax, (ylabel, series) in zip(axes[:, 0], panels_):
        for label, values in series:
            ax.plot(time, values, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if len(series) > 1 or (series and series[0][0]):
            ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel(xlabel)
    axes[0, 0].set_title(title)
    return png_bytes(fig, title)


def gauge_panels(time: np.ndarray, quantities: list[tuple[str, np.ndarray]], gauges: list[str], title: str,
                 xlabel: str = "time since release t (s)") -> bytes:
    """One panel per quantity (``(short label with unit, values on (gauge, time))``), one line per gauge in
    the same colour in every panel, and one legend naming the gauges beside the top panel."""
    n = len(quantities)
    fig, axes = plt.subplots(n, 1, figsize=(8.5, 1.9 * n + 0.9), sharex=True, squeeze=False, layout="constrained")
    lines = []
    for ax, (ylabel, values) in zip(axes[:, 0], quantities):
        lines = [ax.plot(time, values[i], color=f"C{i % 10}", lw=1.3)[0] for i in range(len(gauges))]
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
        finite = np.asarray(values, float)[np.isfinite(values)]
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 0.0)
        if lo >= 0.0:  # discharge, thickness and speed: the axis starts at zero
            ax.set_ylim(0.0, hi * 1.08 if hi > 0 else 1.0)
    axes[-1, 0].set_xlabel(xlabel)
    axes[0, 0].set_title(title)
    if gauges:
        fig.legend(lines, gauges, loc="outside right upper", fontsize=8, title="gauge", title_fontsize=8)
    return png_bytes(fig, title)


def label_log_axis(axis, lo: float, hi: float) -> None:
    """Labelled ticks on a log axis however short its range: 1-2-5 (or every digit) inside a decade."""
    if not (np.isfinite(lo) and np.isfinite(hi) and lo > 0 and hi > 0):
        return
    decades = np.log10(hi / lo)
    if decades >= 2.0:
        axis.set_minor_formatter(NullFormatter())  # minor labels crowd a long log axis
        return
    if decades < 0.3:  # less than a factor of 2: evenly spaced round ticks, as many digits as they need
        locator = matplotlib.ticker.MaxNLocator(4)
        step = np.diff(locator.tick_values(lo, hi))
        digits = max(0, int(-np.floor(np.log10(step.min()))) if step.size and step.min() > 0 else 0)
        axis.set_major_locator(locator)
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.{digits}f}"))
    else:
        subs = (1.0, 2.0, 5.0) if decades >= 0.7 else tuple(float(k) for k in range(1, 10))
        axis.set_major_locator(LogLocator(base=10, subs=subs))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
    axis.set_minor_locator(LogLocator(base=10, subs=tuple(float(k) for k in range(1, 10))))
    axis.set_minor_formatter(NullFormatter())


def case_overview(shots: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]], time: np.ndarray | None,
                  panels_: list[tuple[str, list[tuple[str, np.ndarray]]]], title: str,
                  crest_x: float | None = None) -> bytes:
    """One reservoir case: particle snapshots (one full-width row each, the section is long and low)
    above stacked time-series panels. ``kind``: 0 water, 1 debris; negative entries are padding."""
    xs = np.concatenate([s[1] for s in shots]) if shots else np.zeros(1)
    zs = np.concatenate([s[2] for s in shots]) if shots else np.zeros(1)
    aspect = float(np.ptp(zs) / max(np.ptp(xs), 1e-9)) if shots else 0.0
    shot_h = float(np.clip(9.0 * aspect, 0.9, 3.0)) + 0.4
    heights = [shot_h] * len(shots) + [1.9] * len(panels_)
    fig = plt.figure(figsize=(10, sum(heights) + 0.8), layout="constrained")
    gs = fig.add_gridspec(max(len(heights), 1), 1, height_ratios=heights or [1])
    colours = np.array(["tab:blue", "saddlebrown"])
    for j, (label, px, pz, kind) in enumerate(shots):
        ax = fig.add_subplot(gs[j, 0])
        k = np.asarray(kind, dtype=int)
        keep = k >= 0
        ax.scatter(px[keep], pz[keep], s=1.5, c=colours[np.clip(k[keep], 0, 1)], linewidths=0)
        if crest_x is not None:
            ax.axvline(crest_x, color="k", ls="--", lw=0.8)
        ax.set_title(label, fontsize=9)
        ax.set_xlim(min(xs.min(), crest_x if crest_x is not None else xs.min()) - 0.05 * np.ptp(xs),
                    max(xs.max(), crest_x if crest_x is not None else xs.max()) + 0.05 * np.ptp(xs))
        ax.set_ylim(zs.min() - 0.05 * np.ptp(zs), zs.max() + 0.05 * np.ptp(zs))  # one frame for every snapshot
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
        ax.set_ylabel("z (m)", fontsize=8)
        if j == len(shots) - 1:
            ax.set_xlabel("x (m)", fontsize=8)
    share = None
    for i, (ylabel, series) in enumerate(panels_):
        ax = fig.add_subplot(gs[len(shots) + i, 0], sharex=share)
        share = share or ax
        for label, values in series:
            ax.plot(time, values, label=label)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        if i == len(panels_) - 1:
            ax.set_xlabel("time t (s)")
    fig.suptitle(title)
    if shots:
        handles = [Patch(color="tab:blue", label="water"), Patch(color="saddlebrown", label="debris")]
        if crest_x is not None:
            handles.append(matplotlib.lines.Line2D([], [], color="k", ls="--", lw=0.8, label="crest (overflow counted past it)"))
        fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=8)
    return png_bytes(fig, title)


def scatter(x: np.ndarray, ys: list[tuple[str, np.ndarray]], xlabel: str, ylabel: str, title: str,
            colour: np.ndarray | None = None, colour_label: str = "", log: bool = False) -> bytes:
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    if log:
        ax.set_xscale("log")
        ax.set_yscale("log")
    markers = "os^Dv"
    dense = len(x) > 300  # a cloud of samples: small dots without edges
    for i, (label, y) in enumerate(ys):
        sc = ax.scatter(x, y, c=colour if colour is not None else None, marker=markers[i % 5], label=label,
                        cmap="viridis", s=4 if dense else 30, edgecolors="none" if dense else "k",
                        linewidths=0.3)
    if colour is not None and ys:
        fig.colorbar(sc, ax=ax, label=colour_label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if len(ys) > 1:
        ax.legend(fontsize=8)
    if log:
        ax.autoscale_view()
        label_log_axis(ax.xaxis, *sorted(ax.get_xlim()))
        label_log_axis(ax.yaxis, *sorted(ax.get_ylim()))
    return png_bytes(fig, title)


def parity_and_residuals(observed: np.ndarray, predicted: np.ndarray, loo: np.ndarray | None,
                         title: str, unit: str) -> bytes:
    """Parity plot (fit and leave-one-out) and residuals against the fitted value."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.8), layout="constrained")
    lo = float(np.nanmin([observed.min(), predicted.min()]))
    hi = float(np.nanmax([observed.max(), predicted.max()]))
    a1.plot([lo, hi], [lo, hi], "k--", lw=1)
    a1.scatter(observed, predicted, s=18, label="fit", edgecolors="k", linewidths=0.3)
    if loo is not None:
        a1.scatter(observed, loo, s=14, marker="x", label="leave-one-out")
        a1.legend(fontsize=8)
    a1.set_xlabel(f"simulated ({unit})")
    a1.set_ylabel(f"surface ({unit})")
    a1.set_title("parity")
    a2.axhline(0, color="k", lw=1)
    a2.scatter(predicted, observed - predicted, s=18, edgecolors="k", linewidths=0.3)
    a2.set_xlabel(f"fitted ({unit})")
    a2.set_ylabel(f"residual ({unit})")
    a2.set_title("residuals")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))  # long labels of small values crowd
        a.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
    fig.suptitle(title)
    return png_bytes(fig, title)


def distributions(samples: list[tuple[str, np.ndarray]], xlabel: str, title: str,
                  spike_at: float | None = None, spike_label: str = "") -> bytes:
    """Histogram (density) and empirical CDF of each sample set, side by side; ``spike_at`` marks a value
    that holds a finite share of the samples (e.g. C = 1 where the overflow was clipped to 0)."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
    finite = [s[np.isfinite(s)] for _, s in samples]
    allv = np.concatenate(finite) if finite else np.array([0.0, 1.0])
    lo, hi = float(allv.min()), float(allv.max())
    bins = np.linspace(lo, hi if hi > lo else lo + 1e-9, 60)
    for (label, _), s in zip(samples, finite):
        a1.hist(s, bins=bins, density=True, histtype="step", lw=1.5, label=label)
        srt = np.sort(s)
        a2.plot(srt, np.arange(1, len(srt) + 1) / len(srt), label=label)
    if spike_at is not None:
        a1.axvline(spike_at, color="0.4", ls=":", lw=1)
        a1.annotate(spike_label, xy=(spike_at, 0.97), xycoords=("data", "axes fraction"), xytext=(-6, 0),
                    textcoords="offset points", ha="right", va="top",
                    fontsize=7, color="0.3", bbox={"fc": "white", "ec": "none", "alpha": 0.8})
    a1.set_xlabel(xlabel)
    a1.set_ylabel("probability density")
    a2.set_xlabel(xlabel)
    a2.set_ylabel("cumulative probability")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(title)
    return png_bytes(fig, title)


def error_vs_time(lines: list[tuple[str, np.ndarray, np.ndarray]], xlabel: str, ylabel: str, title: str) -> bytes:
    """Error against wall time, log-log, one line per case (points joined in table order, i.e. by resolution:
    a noisy wall time at small sizes would zigzag a line sorted by time)."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2), layout="constrained")
    for label, t, err in lines:
        ax.loglog(t, err, "o-", label=label)
    if lines:
        ts = np.concatenate([t for _, t, _ in lines])
        es = np.concatenate([e for _, _, e in lines])
        tlo, thi = ax.get_xlim()
        elo, ehi = ax.get_ylim()
        label_log_axis(ax.xaxis, min(tlo, ts.min()), max(thi, ts.max()))
        label_log_axis(ax.yaxis, min(elo, es.min()), max(ehi, es.max()))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if lines:
        ax.legend(fontsize=8)
    return png_bytes(fig, title)


def depth_profiles(panels_: list[tuple[str, list[tuple]]], ylabel: str, title: str) -> bytes:
    """Side-by-side panels of quantities against height: each panel (xlabel, curves), a curve
    (label, values, y[, band_low, band_high]) drawn as a line, with a shaded band when given."""
    fig, axes = plt.subplots(1, len(panels_), figsize=(3.3 * len(panels_), 4.2), layout="constrained", squeeze=False)
    for ax, (xlabel, curves) in zip(axes[0], panels_):
        for curve in curves:
            label, values, y = curve[:3]
            (line,) = ax.plot(values, y, label=label)
            if len(curve) == 5:
                ax.fill_betweenx(y, curve[3], curve[4], color=line.get_color(), alpha=0.2, linewidth=0)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        if curves:
            ax.legend(fontsize=7)
    axes[0][0].set_ylabel(ylabel)
    fig.suptitle(title)
    return png_bytes(fig, title)
