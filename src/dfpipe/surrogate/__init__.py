"""Design of experiments, response surfaces and Monte Carlo capture rates.

``design`` builds the table of reservoir cases from the study config's
``capture`` block, ``surfaces`` fits least-squares response surfaces of the
overflow volumes, ``montecarlo`` samples the capture rates on them.
This package knows nothing of Snakemake, the CLI or the reservoir solver;
it meets them only through files (docs/interfaces.md).
"""

FACTORS = ("tau_B", "eta_B", "slope_deg", "water_level")
"""Factor names, in design order: yield stress (Pa), plastic viscosity (Pa s),
approach slope (degrees), water level (m)."""

FACTOR_UNITS = {"tau_B": "Pa", "eta_B": "Pa s", "slope_deg": "degree", "water_level": "m"}
