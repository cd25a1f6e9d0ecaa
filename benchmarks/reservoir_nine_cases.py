"""The abstract's nine cases (tau_B = 3, 15, 60 Pa x eta_B = 0.01, 0.3, 10 Pa s) in one
reservoir geometry at l0 = 0.04 m, dt = 2.5e-4 s: wall time, load and overflow against the
solid concentration. C_v follows from tau_B by the O'Brien & Julien (1988) law of the Aspen
Pit 1 mudflow, tau = 0.0181 exp(25.7 C_v) Pa (FLO-2D table, reference notes), so density
rises with tau_B as in the abstract.

Run: PYTHONPATH=src python benchmarks/reservoir_nine_cases.py [end_time]
Writes benchmarks/results/reservoir_nine_cases.{csv,md}. One thread (the cases are a few
hundred particles; on the shared 2-core machine wall times are noisy, +-20 %).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numba
import pandas as pd

from dfpipe.reservoir.case import design_of, run_case
from dfpipe.scene import validate

OUT = Path(__file__).parent / "results"


def main(end_time: float = 6.0) -> pd.DataFrame:
    numba.set_num_threads(1)
    block = validate({"debris": {"concentration_law": {"alpha": 0.0181, "beta": 25.7}},
                      "numerics": {"end_time": end_time}}, "reservoir.schema.yaml", "benchmark")
    rows = []
    for tau in (3.0, 15.0, 60.0):
        for eta in (0.01, 0.3, 10.0):
            t0 = time.perf_counter()
            ds = run_case(block, design_of(block, tau_b=tau, eta_b=eta))
            rows.append(dict(
                tau_B=tau, eta_B=eta, C_v=float(ds["solid_concentration"]), density=float(ds["debris_density"]),
                peak_horizontal_load=float(ds["peak_horizontal_load"]), peak_vertical_load=float(ds["peak_vertical_load"]),
                overflow_volume=float(ds["overflow_volume"]), overflow_volume_debris=float(ds["overflow_volume_debris"]),
                overflow_volume_water=float(ds["overflow_volume_water"]), capture_rate=float(ds["capture_rate"]),
                capture_rate_debris=float(ds["capture_rate_debris"]),
                debris_front_x=float(ds["debris_front_x"][-1]), crest_x=float(ds.attrs["crest_x"]),
                particles=int(ds.attrs["particles"]), steps=int(ds.attrs["steps"]),
                wall_time_s=time.perf_counter() - t0))
            print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    OUT.mkdir(exist_ok=True)
    df.to_csv(OUT / "reservoir_nine_cases.csv", index=False)
    (OUT / "reservoir_nine_cases.md").write_text(
        f"# Reservoir: the abstract's nine cases (l0 = 0.04 m, dt = 2.5e-4 s, t_end = {end_time} s, 1 thread)\n\n"
        + df.round(4).to_markdown(index=False) + "\n")
    return df


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 6.0)
