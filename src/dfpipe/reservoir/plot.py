"""PNG of particle snapshots (phase colours) and the probe time series."""

from __future__ import annotations

import numpy as np


def snapshot_png(ds, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dfpipe.io.atomic import save_figure

    times = ds["snapshot_time"].values if "snapshot_time" in ds else np.array([])
    picks = np.unique(np.linspace(0, len(times) - 1, min(4, len(times))).round().astype(int)) if len(times) else []
    fig, axes = plt.subplots(len(picks) + 1, 1, figsize=(9, 2.0 * (len(picks) + 1) + 1), constrained_layout=True)
    axes = np.atleast_1d(axes)
    xmax = float(np.nanmax(ds["snapshot_x"].values)) if len(picks) else 1.0
    for ax, k in zip(axes, picks):
        ph = ds["snapshot_phase"].values[k]
        x, y = ds["snapshot_x"].values[k], ds["snapshot_y"].values[k]
        for p, colour, label in ((0, "tab:blue", "water"), (1, "tab:brown", "debris")):
            sel = ph == p
            ax.scatter(x[sel], y[sel], s=2, c=colour, label=label)
        ax.set_aspect("equal")
        ax.set_xlim(0, xmax * 1.05)
        ax.set_title(f"t = {times[k]:.2f} s", fontsize=9)
    if len(picks):
        axes[0].legend(loc="upper right", fontsize=8)
    ax = axes[-1]
    t = ds["time"].values
    ax.plot(t, ds["horizontal_load"].values, label="horizontal load (N/m)")
    ax.plot(t, ds["vertical_load"].values, label="vertical load (N/m)")
    ax.set_xlabel("time (s)")
    ax2 = ax.twinx()
    ax2.plot(t, 1e3 * ds["overflow_discharge_water"].values, "c--", label="overflow water (L/s/m)")
    ax2.plot(t, 1e3 * ds["overflow_discharge_debris"].values, "k--", label="overflow debris (L/s/m)")
    ax.legend(loc="upper left", fontsize=7)
    ax2.legend(loc="upper right", fontsize=7)
    fig.suptitle(f"tau_B = {ds.attrs['tau_B']:g} Pa, eta_B = {ds.attrs['eta_B']:g} Pa s, "
                 f"theta = {ds.attrs['slope_deg']:g} deg, h = {ds.attrs['water_level']:g} m; "
                 f"C_cap = {float(ds['capture_rate']):.3f}, C_cap^df = {float(ds['capture_rate_debris']):.3f}", fontsize=9)
    save_figure(fig, path)
