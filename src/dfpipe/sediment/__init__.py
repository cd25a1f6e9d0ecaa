"""Sediment stage: 2-D SMAC fluid with porosity (smac.py) coupled two-way to the 3-D DEM engine
(coupling.py), the pressure-driven bed-transport case (transport.py), Rouse fits (rouse.py), bed-load
laws (bedload.py) and the parameter table (outputs.py). Equations and choices: docs/sediment.md."""
