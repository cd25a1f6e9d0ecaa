"""dfpipe: debris-flow hazard-scenario workflow.

Each stage is a plain package (terrain, runout, rheology, reservoir, surrogate,
report) that reads and writes files; Snakemake only decides what runs.
"""

__version__ = "0.1.0"
