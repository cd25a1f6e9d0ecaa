parameters:
  runout.pore_pressure.initial_ratio:
  - 0.3
  - 1.0
  runout.pore_pressure.hydraulic_diffusivity:
  - 1.0e-05
  - 0.01
observations:
  gauges: observations.csv
weights:
  thickness: 1.0
  arrival: 1.0
  pore_pressure: 1.0
method: Nelder-Mead
seed: 0
scan_points: 8
max_evaluations: 12
max_restarts: 0
