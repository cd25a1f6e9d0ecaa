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

DPI = 90


def png_bytes(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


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


def contours(ax, x, y, elevation, labels: bool) -> None:
    """Thin elevation contour lines (about ten levels) so the hillshade reads as relief."""
    if elevation is None or not np.isfinite(elevation).any() or np.nanmax(elevation) == np.nanmin(elevation):
        return
    cs = ax.contour(x, y, elevation, levels=10, colors="k", linewidths=0.4, alpha=0.6)
    if labels:
        ax.clabel(cs, fontsize=6, fmt="%.0f m" if np.nanmax(elevation) - np.nanmin(elevation) > 20 else "%.3g m")


def _map_axes(x, y, shade, title):
    ny, nx = shade.shape
    width = 7.0
    height = float(np.clip(width * ny / max(nx, 1), 2.5, 9.0))
    fig, ax = plt.subplots(figsize=(width + 1.2, height))
    ext = extent_of(x, y)
    ax.imshow(np.ma.masked_invalid(shade), cmap="gray", vmin=0, vmax=1, extent=ext, origin="upper",
              interpolation="nearest")
    ax.set_xlabel("easting x (m)")
    ax.set_ylabel("northing y (m)")
    ax.set_title(title)
    ax.set_aspect("equal")
    return fig, ax, ext


def terrain_map(x, y, shade, overlays: list[tuple[str, np.ndarray, str]], title: str,
                lines: list[tuple[str, np.ndarray]] | None = None, elevation: np.ndarray | None = None) -> bytes:
    """Hillshade and contours with boolean overlays ``(label, mask, colour)`` and gauge masks as lines."""
    fig, ax, ext = _map_axes(x, y, shade, title)
    contours(ax, x, y, elevation, labels=True)
    handles = []
    for label, mask, colour in overlays:
        if not np.any(mask):
            continue
        rgba = np.zeros(mask.shape + (4,))
        rgba[mask] = matplotlib.colors.to_rgba(colour, 0.45)
        ax.imshow(rgba, extent=ext, origin="upper", interpolation="nearest")
        handles.append(Patch(facecolor=colour, alpha=0.45, label=label))
    for label, mask in lines or []:
        rgba = np.zeros(mask.shape + (4,))
        rgba[mask] = (0.0, 0.0, 0.0, 0.9)
        ax.imshow(rgba, extent=ext, origin="upper", interpolation="nearest")
        handles.append(Patch(facecolor="black", label=label))
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.8)
    return png_bytes(fig)


def field_map(x, y, shade, values: np.ndarray, label: str, title: str, cmap: str = "viridis",
              elevation: np.ndarray | None = None) -> bytes:
    """A non-negative field over the hillshade; cells where it is zero stay uncoloured."""
    fig, ax, ext = _map_axes(x, y, shade, title)
    contours(ax, x, y, elevation, labels=False)
    shown = np.ma.masked_where(~(np.isfinite(values) & (values > 0)), values)
    if shown.count():
        im = ax.imshow(shown, cmap=cmap, extent=ext, origin="upper", interpolation="nearest", alpha=0.85)
        fig.colorbar(im, ax=ax, label=label, shrink=0.8)
    else:
        ax.text(0.5, 0.5, "zero everywhere", transform=ax.transAxes, ha="center", va="center")
    return png_bytes(fig)


def map_frames(x, y, shade, frames: list[tuple[str, np.ndarray]], label: str, title: str,
               cmap: str = "viridis") -> bytes:
    """Several maps of one field (e.g. flow thickness at chosen times) on one colour scale."""
    n = len(frames)
    cols = min(n, 3)
    rows = -(-n // cols)
    ny, nx = shade.shape
    w = 4.2
    h = float(np.clip(w * ny / max(nx, 1), 1.2, 5.0))
    fig, axes = plt.subplots(rows, cols, figsize=(w * cols, h * rows + 1.0), squeeze=False)
    finite = [v[np.isfinite(v)] for _, v in frames]
    vmax = max((float(f.max()) for f in finite if f.size), default=1.0) or 1.0
    ext = extent_of(x, y)
    im = None
    for ax, (lab, v) in zip(axes.flat, frames):
        ax.imshow(np.ma.masked_invalid(shade), cmap="gray", vmin=0, vmax=1, extent=ext, origin="upper")
        shown = np.ma.masked_where(~(np.isfinite(v) & (v > 0)), v)
        im = ax.imshow(shown, cmap=cmap, vmin=0, vmax=vmax, extent=ext, origin="upper", interpolation="nearest")
        ax.set_title(lab, fontsize=9)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(title)
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), label=label, shrink=0.8)
    return png_bytes(fig)


def time_series(time: np.ndarray, series: list[tuple[str, np.ndarray]], ylabel: str, title: str,
                xlabel: str = "time since release t (s)") -> bytes:
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for label, values in series:
        ax.plot(time, values, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if series:
        ax.legend(fontsize=8)
    return png_bytes(fig)


def panels(time: np.ndarray, panels_: list[tuple[str, list[tuple[str, np.ndarray]]]], title: str,
           xlabel: str = "time since release t (s)") -> bytes:
    """Stacked time-series panels sharing the time axis: ``[(ylabel, [(label, values)])]``."""
    n = len(panels_)
    fig, axes = plt.subplots(n, 1, figsize=(7, 2.4 * n + 0.6), sharex=True, squeeze=False)
    for ax, (ylabel, series) in zip(axes[:, 0], panels_):
        for label, values in series:
            ax.plot(time, values, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if len(series) > 1 or (series and series[0][0]):
            ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel(xlabel)
    axes[0, 0].set_title(title)
    return png_bytes(fig)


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
    fig = plt.figure(figsize=(10, sum(heights) + 0.8))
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
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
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
        fig.legend(handles=handles, loc="upper right", ncol=3, fontsize=8)
    fig.tight_layout()
    return png_bytes(fig)


def scatter(x: np.ndarray, ys: list[tuple[str, np.ndarray]], xlabel: str, ylabel: str, title: str,
            colour: np.ndarray | None = None, colour_label: str = "", log: bool = False) -> bytes:
    fig, ax = plt.subplots(figsize=(6, 4))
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
    return png_bytes(fig)


def parity_and_residuals(observed: np.ndarray, predicted: np.ndarray, loo: np.ndarray | None,
                         title: str, unit: str) -> bytes:
    """Parity plot (fit and leave-one-out) and residuals against the fitted value."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.8))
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
    fig.suptitle(title)
    return png_bytes(fig)


def distributions(samples: list[tuple[str, np.ndarray]], xlabel: str, title: str) -> bytes:
    """Histogram (density) and empirical CDF of each sample set, side by side."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    finite = [s[np.isfinite(s)] for _, s in samples]
    allv = np.concatenate(finite) if finite else np.array([0.0, 1.0])
    lo, hi = float(allv.min()), float(allv.max())
    bins = np.linspace(lo, hi if hi > lo else lo + 1e-9, 60)
    for (label, _), s in zip(samples, finite):
        a1.hist(s, bins=bins, density=True, histtype="step", lw=1.5, label=label)
        srt = np.sort(s)
        a2.plot(srt, np.arange(1, len(srt) + 1) / len(srt), label=label)
    a1.set_xlabel(xlabel)
    a1.set_ylabel("probability density")
    a2.set_xlabel(xlabel)
    a2.set_ylabel("cumulative probability")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(title)
    return png_bytes(fig)


def error_vs_time(lines: list[tuple[str, np.ndarray, np.ndarray]], xlabel: str, ylabel: str, title: str) -> bytes:
    """Error against wall time, log-log, one line per case (points joined in table order, i.e. by resolution:
    a noisy wall time at small sizes would zigzag a line sorted by time)."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for label, t, err in lines:
        ax.loglog(t, err, "o-", label=label)
    for axis in (ax.xaxis, ax.yaxis):  # minor labels crowd a short log axis
        axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if lines:
        ax.legend(fontsize=8)
    return png_bytes(fig)
