"""Map figures of the report: terrain, runout fields and frames, zoomed to where the flow went.

A :class:`Base` is the terrain a map is drawn on (cell-centre coordinates,
hillshade, elevation) and the window of it that is shown. :func:`zoom` picks
the window: the bounding box of the wetted cells with a margin, widened so it
is never more than ``MAX_ASPECT`` times longer than wide, and the whole grid
when the flow covers most of it. A zoomed map gets an overview of the whole
terrain with the window outlined. Every map is north-up with equal aspect, a
scale bar, and a colour bar or legend stating units.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Patch, Rectangle
from matplotlib.ticker import MaxNLocator

from dfpipe.report.figures import contours, extent_of, png_bytes

MARGIN = 0.15  # of the wetted box's larger side, each way
MIN_MARGIN_CELLS = 3
MIN_CELLS = 12  # smallest window side (cells)
MAX_ASPECT = 3.0  # longest window side / shortest
FULL_FRACTION = 0.5  # a window covering more of the grid than this shows the whole grid
OVERVIEW_BELOW = 0.35  # windows smaller than this fraction of the grid get an overview inset


@dataclass
class Base:
    x: np.ndarray  # cell centres, ascending
    y: np.ndarray  # cell centres, descending (row 0 north)
    shade: np.ndarray
    elevation: np.ndarray | None = None
    release: np.ndarray | None = None  # release cells (always inside the zoomed window)
    gauges: np.ndarray | None = None  # gauge-line cells
    rows: slice = field(default_factory=lambda: slice(None))
    cols: slice = field(default_factory=lambda: slice(None))

    def crop(self, a):
        return None if a is None else np.asarray(a)[self.rows, self.cols]

    @property
    def shape(self):
        return self.shade.shape

    @property
    def window_fraction(self) -> float:
        r = range(*self.rows.indices(self.shape[0]))
        c = range(*self.cols.indices(self.shape[1]))
        return len(r) * len(c) / max(self.shape[0] * self.shape[1], 1)

    @property
    def zoomed(self) -> bool:
        return self.window_fraction < 0.999

    def extent(self):
        return extent_of(self.x[self.cols], self.y[self.rows])

    def full_extent(self):
        return extent_of(self.x, self.y)


def _grow(lo: int, hi: int, want: int, n: int) -> tuple[int, int]:
    """Widen [lo, hi) to ``want`` cells about its centre, kept inside [0, n)."""
    want = min(want, n)
    if hi - lo >= want:
        return lo, hi
    extra = want - (hi - lo)
    lo = lo - extra // 2
    hi = lo + want
    if lo < 0:
        lo, hi = 0, want
    if hi > n:
        lo, hi = n - want, n
    return lo, hi


def zoom(base: Base, wetted: np.ndarray, margin: float = MARGIN) -> Base:
    """``base`` windowed to the cells where ``wetted`` is true, with a margin (see the module docstring)."""
    wetted = np.asarray(wetted, bool)
    if base.release is not None and base.release.shape == wetted.shape:
        wetted = wetted | base.release
    ny, nx = wetted.shape
    if not wetted.any():
        return replace(base, rows=slice(None), cols=slice(None))
    rr, cc = np.nonzero(wetted)
    r0, r1, c0, c1 = rr.min(), rr.max() + 1, cc.min(), cc.max() + 1
    pad = max(MIN_MARGIN_CELLS, int(np.ceil(margin * max(r1 - r0, c1 - c0))))
    r0, r1, c0, c1 = max(r0 - pad, 0), min(r1 + pad, ny), max(c0 - pad, 0), min(c1 + pad, nx)
    r0, r1 = _grow(r0, r1, max(MIN_CELLS, int(np.ceil((c1 - c0) / MAX_ASPECT))), ny)
    c0, c1 = _grow(c0, c1, max(MIN_CELLS, int(np.ceil((r1 - r0) / MAX_ASPECT))), nx)
    if (r1 - r0) * (c1 - c0) > FULL_FRACTION * nx * ny:
        return replace(base, rows=slice(None), cols=slice(None))
    return replace(base, rows=slice(int(r0), int(r1)), cols=slice(int(c0), int(c1)))


def nice_length(span: float) -> float:
    """A round length (1, 2 or 5 × 10^k) near a fifth of ``span``."""
    target = max(span / 5.0, 1e-9)
    k = np.floor(np.log10(target))
    for m in (5.0, 2.0, 1.0):
        if m * 10**k <= target:
            return float(m * 10**k)
    return float(10**k)


def scale_bar(ax, extent, fontsize=8) -> None:
    """A black bar of a round length with its label, lower left, on a white box."""
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    length = nice_length(extent[1] - extent[0])
    label = f"{length / 1000:g} km" if length >= 1000 else f"{length:g} m"
    bar = AnchoredSizeBar(ax.transData, length, label, "lower left", pad=0.4, borderpad=0.5, sep=3,
                          frameon=True, size_vertical=(extent[3] - extent[2]) / 120,
                          fontproperties={"size": fontsize})
    bar.patch.set_alpha(0.8)
    ax.add_artist(bar)


def _draw_base(ax, base: Base, contour_lines: bool = True, labels: bool = False) -> list:
    ext = base.extent()
    shade = base.crop(base.shade)
    smooth = max(shade.shape) < 200  # a zoomed 10 m grid shows its cells; the relief reads better smoothed
    ax.imshow(np.ma.masked_invalid(shade), cmap="gray", vmin=0, vmax=1, extent=ext, origin="upper",
              interpolation="bilinear" if smooth else "nearest")
    handles = []
    if contour_lines and base.elevation is not None:
        step = contours(ax, base.x[base.cols], base.y[base.rows], base.crop(base.elevation), labels=labels)
        if step:
            handles.append(matplotlib.lines.Line2D([], [], color="k", lw=0.6, alpha=0.6,
                                                   label=f"contours every {step:g} m"))
    ax.set_xlim(ext[0], ext[1])
    ax.set_ylim(ext[2], ext[3])
    ax.set_aspect("equal")
    return handles


def overview(ax, base: Base, title: str = "whole terrain") -> None:
    """The whole hillshade with the shown window outlined in red; no ticks (a scale bar instead)."""
    ax.set_label("overview")
    full = replace(base, rows=slice(None), cols=slice(None))
    _draw_base(ax, full, contour_lines=False)
    e = base.extent()
    ax.add_patch(Rectangle((e[0], e[2]), e[1] - e[0], e[3] - e[2], fill=False, ec="red", lw=1.5))
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=8)
    scale_bar(ax, full.full_extent(), fontsize=6)


def _axes_label(ax, fontsize=9, nbins=5):
    ax.set_xlabel("easting x (m)", fontsize=fontsize)
    ax.set_ylabel("northing y (m)", fontsize=fontsize)
    ax.xaxis.set_major_locator(MaxNLocator(nbins))
    ax.yaxis.set_major_locator(MaxNLocator(nbins))
    ax.tick_params(labelsize=fontsize - 1)
    ax.ticklabel_format(useOffset=False, style="plain")


def _map_figure(base: Base, side: bool):
    """Figure with the main map (and a side column for the overview); returns (fig, ax, side_ax)."""
    ny = len(range(*base.rows.indices(base.shape[0])))
    nx = len(range(*base.cols.indices(base.shape[1])))
    w = 6.4
    h = float(np.clip(w * ny / max(nx, 1), 1.6, 8.5))  # the map's own height; titles and labels come on top
    fig = plt.figure(figsize=(w + (2.6 if side else 1.6), max(h + 1.3, 3.0 if side else 2.6)), layout="constrained")
    if side:
        gs = fig.add_gridspec(2, 2, width_ratios=[w, 2.0], height_ratios=[1, 1])
        ax = fig.add_subplot(gs[:, 0])
        side_ax = fig.add_subplot(gs[0, 1])
        return fig, ax, side_ax, gs
    ax = fig.add_subplot(1, 1, 1)
    return fig, ax, None, None


def terrain_map(base: Base, overlays: list[tuple[str, np.ndarray, str]], title: str,
                lines: list[tuple[str, np.ndarray]] | None = None, window: Base | None = None) -> bytes:
    """Hillshade and contours with boolean overlays ``(label, mask, colour)`` and gauge masks as lines;
    ``window`` (a zoomed Base) is outlined as the area the runout maps show."""
    fig, ax, _, _ = _map_figure(base, side=False)
    handles = _draw_base(ax, base, labels=True)
    ext = base.extent()
    for label, mask, colour in overlays:
        if not np.any(mask):
            continue
        rgba = np.zeros(mask.shape + (4,))
        rgba[mask] = matplotlib.colors.to_rgba(colour, 0.45)
        ax.imshow(base.crop(rgba), extent=ext, origin="upper", interpolation="nearest")
        handles.append(Patch(facecolor=colour, alpha=0.45, label=label))
    for label, mask in lines or []:
        rgba = np.zeros(mask.shape + (4,))
        rgba[mask] = (0.0, 0.0, 0.0, 0.9)
        ax.imshow(base.crop(rgba), extent=ext, origin="upper", interpolation="nearest")
        handles.append(Patch(facecolor="black", label=label))
    if window is not None and window.zoomed:
        e = window.extent()
        ax.add_patch(Rectangle((e[0], e[2]), e[1] - e[0], e[3] - e[2], fill=False, ec="red", lw=1.2, ls="--"))
        handles.append(matplotlib.lines.Line2D([], [], color="red", ls="--", lw=1.2, label="area of the runout maps"))
    scale_bar(ax, ext)
    _axes_label(ax)
    ax.set_title(title)
    if handles:
        fig.legend(handles=handles, loc="outside right upper", fontsize=8, framealpha=0.9)
    return png_bytes(fig, title)


def field_map(base: Base, values: np.ndarray, label: str, title: str, cmap: str = "viridis") -> bytes:
    """A non-negative field over the hillshade in ``base``'s window; cells where it is zero stay uncoloured."""
    side = base.zoomed and base.window_fraction < OVERVIEW_BELOW
    fig, ax, side_ax, gs = _map_figure(base, side)
    handles = _draw_base(ax, base)
    v = base.crop(values)
    shown = np.ma.masked_where(~(np.isfinite(v) & (v > 0)), v)
    if shown.count():
        im = ax.imshow(shown, cmap=cmap, extent=base.extent(), origin="upper", interpolation="nearest", alpha=0.85)
        fig.colorbar(im, ax=ax, label=label, shrink=0.85)
    else:
        ax.text(0.5, 0.5, "zero everywhere", transform=ax.transAxes, ha="center", va="center")
    scale_bar(ax, base.extent())
    _axes_label(ax)
    ax.set_title(title)
    if side_ax is not None:
        overview(side_ax, base)
    if handles:
        if side_ax is not None:
            leg_ax = fig.add_subplot(gs[1, 1])
            leg_ax.axis("off")
            leg_ax.legend(handles=handles, loc="upper center", fontsize=8, frameon=False)
        else:
            ax.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.8)
    return png_bytes(fig, title)


def frame_layout(n: int, aspect: float) -> tuple[int, int]:
    """(rows, columns) for ``n`` panels of height/width ``aspect``: wide windows stack in fewer columns."""
    cols = 3 if aspect >= 0.6 else 2 if aspect >= 0.25 else 1
    cols = min(cols, n)
    return -(-n // cols), cols


def map_frames(base: Base, frames: list[tuple[str, np.ndarray]], label: str, title: str,
               cmap: str = "viridis") -> bytes:
    """Several maps of one field (e.g. flow thickness at output times) on one colour scale, in ``base``'s
    window; panels share their axes, so only the outer ones carry tick labels."""
    n = len(frames)
    ny = len(range(*base.rows.indices(base.shape[0])))
    nx = len(range(*base.cols.indices(base.shape[1])))
    aspect = ny / max(nx, 1)
    rows, cols = frame_layout(n, aspect)
    pw = 9.6 / cols
    ph = float(np.clip(pw * aspect, 1.0, 6.0))
    fig, axes = plt.subplots(rows, cols, figsize=(pw * cols + 1.4, ph * rows + 1.2), squeeze=False,
                             sharex=True, sharey=True, layout="constrained")
    finite = [v[np.isfinite(v)] for _, v in frames]
    vmax = max((float(f.max()) for f in finite if f.size), default=1.0) or 1.0
    ext = base.extent()
    im = None
    for k, (ax, (lab, v)) in enumerate(zip(axes.flat, frames)):
        _draw_base(ax, base, contour_lines=False)
        c = base.crop(v)
        shown = np.ma.masked_where(~(np.isfinite(c) & (c > 0)), c)
        im = ax.imshow(shown, cmap=cmap, vmin=0, vmax=vmax, extent=ext, origin="upper", interpolation="nearest")
        ax.set_title(lab, fontsize=9)
        ax.xaxis.set_major_locator(MaxNLocator(3 if cols > 1 else 5, prune="both" if cols > 1 else None))
        ax.yaxis.set_major_locator(MaxNLocator(4, prune="both" if rows > 1 else None))
        ax.tick_params(labelsize=7)
        ax.ticklabel_format(useOffset=False, style="plain")
        if k == 0:
            scale_bar(ax, ext, fontsize=7)
    for ax in axes.flat:
        ax.label_outer()
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    for ax in axes[-1, :]:
        ax.set_xlabel("easting x (m)", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("northing y (m)", fontsize=8)
    last = n - 1  # the bottom row may be short: its hidden neighbours leave tick labels to the row above
    for j in range(cols):
        r = rows - 1 if (rows - 1) * cols + j <= last else rows - 2
        if r >= 0:
            axes[r, j].tick_params(labelbottom=True)
            axes[r, j].set_xlabel("easting x (m)", fontsize=8)
    fig.suptitle(title)
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), label=label, shrink=0.8)
    return png_bytes(fig, title)
