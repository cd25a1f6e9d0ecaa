"""2-D MPS (moving particle semi-implicit) solver for a debris flow entering a reservoir.

Koshizuka & Oka (1996) particle interaction models, a semi-implicit pressure
Poisson equation with a mixed divergence/density source and quasi-compressibility,
polygon (line-segment) walls with tabulated wall weights (Harada et al. 2008 line
of work), Bingham debris (Papanastasiou-regularised) and Newtonian water with
implicit viscosity. See docs/reservoir.md.

The package knows nothing of Snakemake or the CLI; ``case.run_case`` turns a
validated ``reservoir`` scene block into a result dataset.
"""
