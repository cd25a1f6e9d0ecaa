parameters:
  runout.friction.friction_angle_deg:
  - 12.0
  - 32.0
observations:
  gauges: observations.csv
weights:
  thickness: 1.0
  arrival: 1.0
  pore_pressure: 0.0
method: Nelder-Mead
seed: 0
scan_points: 8
max_evaluations: 12
max_restarts: 1
