"""Streaming aggregation of member files into probability, percentile and class maps.

Members are read one at a time; per cell the accumulator keeps exceedance counts (one per
threshold), class counts and, for the percentiles, a fixed histogram per quantity
(``histogram_bins`` bins of uint16 counts), so memory is cells x (thresholds + classes +
4 x bins) and does not grow with the member count.

Percentiles from the histogram: the p-th percentile is the k-th smallest member value with
k = ceil(p N / 100) (numpy's ``inverted_cdf``); the histogram finds the bin holding that order
statistic exactly and places the value inside the bin by linear interpolation of the rank
(in log10 for the log-spaced peak bins). The result therefore lies in the same bin as the exact
percentile: its relative error is below r - 1 with r = (high/low)^(1/(bins - 1)) the bin ratio
(256 bins over 1e-3 .. 1e2 m: 4.6 %); arrival time (linear bins over 0 .. end_time) within one
bin width. Zero peaks (cell not reached) have a bin of their own and read exactly 0; a member that
never reaches a cell has no arrival time, and an arrival percentile is NaN where fewer than k
members arrived. Values outside the range are clipped into the first / last bin.

Monte Carlo standard error of a probability p from N members: sqrt(p (1 - p) / N).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from dfpipe.dispatch import jit
from dfpipe.errors import InputError
from dfpipe.variables import Var, array

ABBR = {"peak_flow_thickness": "pft", "peak_pressure": "ppr", "peak_speed": "pfv", "arrival_time": "arrival_time"}
UNITS = {"peak_flow_thickness": "m", "peak_pressure": "kPa", "peak_speed": "m s-1", "arrival_time": "s"}
LOG_QUANTITIES = ("peak_flow_thickness", "peak_speed", "peak_pressure")
PERCENTILE_QUANTITIES = (*LOG_QUANTITIES, "arrival_time")
# ensemble.nc: every variable, its dims, units and long name (written by Accumulator.dataset, shown
# in docs/interfaces.md); {q} is a quantity (probabilities: LOG_QUANTITIES, percentiles: also
# arrival_time), {abbr} its ABBR, {units} its UNITS, {scheme} an intensity scheme of the block.
VARIABLES = {
    "probability_{q}": Var(("threshold_{abbr}", "y", "x"), "1", "fraction of members with {q} above the threshold"),
    "standard_error_{q}": Var(("threshold_{abbr}", "y", "x"), "1", "Monte Carlo standard error sqrt(p (1 - p) / N)"),
    "percentile_{q}": Var(("percentile", "y", "x"), "{units}",
                          "percentile of {q} over members (histogram estimate)"),
    "class_probability_{scheme}": Var(("class_{scheme}", "y", "x"), "1", "fraction of members in each {scheme} class"),
    "max_standard_error": Var(("members_used", "map"), "1", "largest per-cell Monte Carlo standard error of each "
                              "probability map after the first n members"),
    "gauge_discharge_percentile": Var(("percentile", "gauge", "time"), "m3 s-1",
                                      "percentile of the gauge discharge over members (linear between members; a member at rest or ended "
                                      "counts 0 after its last output time)", "scenes with gauges"),
    "gauge_reached_share": Var(("gauge",), "1", "fraction of members whose flow reached the gauge (discharge above "
                               "0 at some output time)", "scenes with gauges"),
}


@jit
def _bin_log(values, lo_log, inv_w, hist):
    """Bin 0: zero (or NaN); bins 1..nb-1 log-spaced from 10**lo_log, clipped at both ends."""
    nb_ = hist.shape[1]
    for c in range(values.size):
        v = values[c]
        if v > 0.0:
            b = int(math.floor((math.log10(v) - lo_log) * inv_w)) + 1
            if b < 1:
                b = 1
            elif b > nb_ - 1:
                b = nb_ - 1
        else:
            b = 0
        hist[c, b] += 1


@jit
def _bin_linear(values, lo, inv_w, hist):
    """Linear bins from lo; NaN (never arrived) is not counted."""
    nb_ = hist.shape[1]
    for c in range(values.size):
        v = values[c]
        if v == v:
            b = int(math.floor((v - lo) * inv_w))
            if b < 0:
                b = 0
            elif b > nb_ - 1:
                b = nb_ - 1
            hist[c, b] += 1


@jit
def _read_percentiles(hist, ranks, log_bins, lo, w, out):
    """out[j, c]: the value of rank ranks[j] (1-based, ascending) in cell c's histogram."""
    nc, nb_ = hist.shape
    nr = ranks.size
    for c in range(nc):
        cum = 0
        j = 0
        for b in range(nb_):
            n = hist[c, b]
            if n == 0:
                continue
            prev = cum
            cum += n
            while j < nr and cum >= ranks[j]:
                frac = (ranks[j] - prev - 0.5) / n
                if log_bins:
                    out[j, c] = 0.0 if b == 0 else 10.0 ** (lo + (b - 1 + frac) * w)
                else:
                    out[j, c] = lo + (b + frac) * w
                j += 1
            if j == nr:
                break
        while j < nr:
            out[j, c] = np.nan
            j += 1


class Accumulator:
    """Running counts and histograms of an ensemble's member files."""

    def __init__(self, block: dict, shape: tuple[int, int], end_time: float):
        self.block = block
        self.shape = shape
        self.ncell = shape[0] * shape[1]
        self.n = 0
        self.bins = int(block["histogram_bins"])
        self.thresholds = {q: [float(t) for t in block["thresholds"][q]] for q in LOG_QUANTITIES}
        self.counts = {q: np.zeros((len(t), self.ncell), dtype=np.uint32) for q, t in self.thresholds.items()}
        self.schemes = block["intensity"]
        self.class_counts = {s: np.zeros((len(t), self.ncell), dtype=np.uint32) for s, t in self.schemes.items()}
        dtype = np.uint16 if int(block["members"]) < 65536 else np.uint32
        self.hist = {q: np.zeros((self.ncell, self.bins), dtype=dtype) for q in PERCENTILE_QUANTITIES}
        self.ranges = {}
        for q in LOG_QUANTITIES:
            lo, hi = (float(v) for v in block["histogram_range"][q])
            w = (math.log10(hi) - math.log10(lo)) / (self.bins - 1)
            self.ranges[q] = (math.log10(lo), w)
        self.end_time = float(end_time)
        self.ranges["arrival_time"] = (0.0, self.end_time / self.bins)
        self.mask = None
        self.se_history = []  # per member count: the largest standard error of each probability map
        self.rows = []
        self.gauges: list[tuple[list[str], np.ndarray, np.ndarray]] = []  # per member: names, time, discharge

    def map_labels(self) -> list[str]:
        labels = [f"P[{q} > {t:g} {UNITS[q]}]" for q in LOG_QUANTITIES for t in self.thresholds[q]]
        return labels + [f"P[{s} = {c['name']}]" for s, table in self.schemes.items() for c in table]

    def add_gauges(self, member: xr.Dataset) -> None:
        if "gauge_discharge" in member.variables:
            self.gauges.append(([str(g) for g in member["gauge"].values], member["time"].values.astype(float),
                                np.asarray(member["gauge_discharge"].values, dtype=float)))

    def gauge_bands(self, ds: xr.Dataset) -> None:
        """Percentile bands of the gauge series over members, and the share that reached each gauge."""
        if not self.gauges or len(self.gauges) != self.n:
            return
        names = self.gauges[0][0]
        if any(g[0] != names for g in self.gauges):
            raise InputError("members have different gauges", key="gauge")
        time = max((g[1] for g in self.gauges), key=len)
        series = np.zeros((self.n, len(names), time.size))
        for m, (_, t, q) in enumerate(self.gauges):
            if not np.allclose(t, time[:t.size]):
                raise InputError("members have different output times (runout.time.output_interval)", key="time")
            series[m, :, :t.size] = q
        pct = np.asarray(self.block["percentiles"], dtype=float)
        ds.coords["gauge"] = ("gauge", names)
        ds.coords["time"] = ("time", time, {"units": "s", "long_name": "output time of the members"})
        ds["gauge_discharge_percentile"] = array(VARIABLES, "gauge_discharge_percentile",
                                                 np.percentile(series, pct, axis=0))
        ds["gauge_reached_share"] = array(VARIABLES, "gauge_reached_share", (series > 0).any(axis=2).mean(axis=0))

    def add(self, member: xr.Dataset, name: str = "member") -> None:
        self.add_gauges(member)
        if member["peak_flow_thickness"].shape != self.shape:
            raise InputError(f"grid {member['peak_flow_thickness'].shape} differs from the first member's "
                             f"{self.shape}", file=name, key="peak_flow_thickness")
        h = np.asarray(member["peak_flow_thickness"].values, dtype=np.float64).ravel()
        if self.mask is None:
            self.mask = ~np.isfinite(h)
        for q in LOG_QUANTITIES:
            v = np.asarray(member[q].values, dtype=np.float64).ravel()
            for k, t in enumerate(self.thresholds[q]):
                self.counts[q][k] += v > t
            lo, w = self.ranges[q]
            _bin_log(v, lo, 1.0 / w, self.hist[q])
        lo, w = self.ranges["arrival_time"]
        _bin_linear(np.asarray(member["arrival_time"].values, dtype=np.float64).ravel(), lo, 1.0 / w,
                    self.hist["arrival_time"])
        for s in self.schemes:
            var = f"class_{s}"
            if var not in member:
                raise InputError("class map missing (member written with other intensity tables?)", file=name,
                                 key=var)
            cls = np.asarray(member[var].values).ravel()
            for k in range(len(self.schemes[s])):
                self.class_counts[s][k] += cls == k + 1
        self.n += 1
        self.se_history.append([float(np.max(self._se(c))) for c in self._all_counts()])
        self.rows.append({"member": member.attrs.get("member", name),
                          **{k.split(":", 1)[1]: v for k, v in member.attrs.items() if k.startswith("value:")},
                          "initial_volume [m3]": member.attrs.get("initial_volume"),
                          "steps": member.attrs.get("steps"), "stop_reason": member.attrs.get("stop_reason"),
                          "solver_wall_time [s]": member.attrs.get("solver_wall_time_s")})

    def _all_counts(self):
        for q in LOG_QUANTITIES:
            yield from self.counts[q]
        for s in self.schemes:
            yield from self.class_counts[s]

    def _se(self, counts):
        p = counts / self.n
        return np.sqrt(p * (1.0 - p) / self.n)

    def percentiles(self, q: str) -> np.ndarray:
        pct = np.asarray(self.block["percentiles"], dtype=float)
        order = np.argsort(pct)
        ranks = np.maximum(np.ceil(pct[order] * self.n / 100.0 - 1e-9), 1).astype(np.int64)
        out = np.empty((pct.size, self.ncell))
        lo, w = self.ranges[q]
        _read_percentiles(self.hist[q], ranks, q != "arrival_time", lo, w, out)
        res = np.empty_like(out)
        res[order] = out
        return res

    def dataset(self, x, y) -> xr.Dataset:
        if self.n == 0:
            raise InputError("no member files")
        ny, nx = self.shape
        ds = xr.Dataset(coords={"y": y, "x": x})
        nan = self.mask.reshape(ny, nx)

        def grid(a):
            return np.where(nan, np.nan, np.asarray(a, dtype=np.float32).reshape(-1, ny, nx))

        for q in LOG_QUANTITIES:
            dim = f"threshold_{ABBR[q]}"
            ds.coords[dim] = (dim, np.asarray(self.thresholds[q]), {"units": UNITS[q],
                                                                     "long_name": f"threshold of {q}"})
            p = self.counts[q] / self.n
            se = np.sqrt(p * (1 - p) / self.n)
            dims, values, a = array(VARIABLES, "probability_{q}", grid(p), q=q, abbr=ABBR[q])
            ds[f"probability_{q}"] = (dims, values, {**a, "max_standard_error": se.max(axis=1)})
            ds[f"standard_error_{q}"] = array(VARIABLES, "standard_error_{q}", grid(se), q=q, abbr=ABBR[q])
        pct = np.asarray(self.block["percentiles"], dtype=float)
        ds.coords["percentile"] = ("percentile", pct, {"units": "percent", "long_name": "percentile over members"})
        for q in PERCENTILE_QUANTITIES:
            ds[f"percentile_{q}"] = array(VARIABLES, "percentile_{q}", grid(self.percentiles(q)), q=q, units=UNITS[q])
        for s, table in self.schemes.items():
            dim = f"class_{s}"
            ds.coords[dim] = (dim, [c["name"] for c in table], {"long_name": f"{s} class"})
            p = self.class_counts[s] / self.n
            se = np.sqrt(p * (1 - p) / self.n)
            from dfpipe.intensity.classes import describe

            dims, values, a = array(VARIABLES, "class_probability_{scheme}", grid(p), scheme=s)
            ds[f"class_probability_{s}"] = (dims, values, {**a, "rules": "; ".join(describe(table)),
                                                           "max_standard_error": se.max(axis=1)})
        labels = self.map_labels()
        ds.coords["map"] = ("map", labels, {"long_name": "probability map"})
        ds.coords["members_used"] = ("members_used", np.arange(1, self.n + 1), {
            "units": "1", "long_name": "members aggregated so far"})
        ds["max_standard_error"] = array(VARIABLES, "max_standard_error", np.asarray(self.se_history))
        lo_hi = {q: list(self.block["histogram_range"][q]) for q in LOG_QUANTITIES}
        ratio = {q: 10 ** self.ranges[q][1] for q in LOG_QUANTITIES}
        ds.attrs.update(
            members=self.n, sampler=str(self.block["sampler"]), histogram_bins=self.bins,
            percentile_method="k-th smallest member value, k = ceil(p N / 100), read from fixed per-cell "
            "histograms (log-spaced for the peaks, linear for arrival time) with linear rank interpolation "
            "inside the bin; lies in the bin of the exact value",
            histogram_ranges=str(lo_hi), histogram_bin_ratio=str({q: round(r, 5) for q, r in ratio.items()}),
            arrival_bin_width_s=self.ranges["arrival_time"][1],
            standard_error="sqrt(p (1 - p) / N) per cell; max_standard_error attribute: its largest value per map",
        )
        self.gauge_bands(ds)
        cut = cut_short(self.rows)
        ds.attrs["members_cut_short"] = len(cut)
        ds.attrs["members_cut_short_names"] = " ".join(cut)
        return ds


CUT_SHORT = "end_time"  # the runout's stop_reason of a run that reached its end time still moving


def cut_short(rows: list[dict]) -> list[str]:
    """Members whose runout reached runout.time.end_time before the flow came to rest: their peak
    maps and footprint are of a flow cut short."""
    return [str(r["member"]) for r in rows if r.get("stop_reason") == CUT_SHORT]


def aggregate(block: dict, member_files: list[str], progress=None) -> tuple[xr.Dataset, list[dict], str | None]:
    """Stream the member files (in the order given) into the ensemble dataset and member rows."""
    from dfpipe.ensemble.member import read_member
    from dfpipe.io.grid import crs_wkt_of

    if not member_files:
        raise InputError("no member files given")
    acc, x, y, crs = None, None, None, None
    for i, path in enumerate(member_files):
        m = read_member(path)
        if acc is None:
            x, y, crs = m["x"].values, m["y"].values, crs_wkt_of(m)
            acc = Accumulator(block, m["peak_flow_thickness"].shape, float(m.attrs.get("end_time", 0.0)) or
                              float(np.nanmax(m["arrival_time"].values)) + 1.0)
        acc.add(m, str(path))
        if progress and (i + 1) % 16 == 0:
            progress(f"{i + 1} of {len(member_files)} members aggregated")
    return acc.dataset(x, y), acc.rows, crs
