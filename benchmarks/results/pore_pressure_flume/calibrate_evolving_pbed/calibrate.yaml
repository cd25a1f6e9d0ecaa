parameters:
  runout.pore_pressure.initial_ratio:
  - 0.5
  - 1.0
  runout.pore_pressure.hydraulic_diffusivity:
  - 1.0e-06
  - 0.005
observations:
  gauges: observations.csv
weights:
  thickness: 0.0
  arrival: 0.0
  pore_pressure: 1.0
method: Nelder-Mead
seed: 0
scan_points: 8
max_evaluations: 12
max_restarts: 0
