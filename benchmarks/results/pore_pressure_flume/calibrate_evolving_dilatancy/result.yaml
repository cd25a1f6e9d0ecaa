scene: scene.yaml
calibration: calibrate.yaml
objective: 0.546545482220426
residuals: 366
evaluations: 41
refinement: 'Nelder-Mead: Maximum number of function evaluations has been exceeded.'
parameters:
  runout.pore_pressure.initial_ratio:
    value: 0.6671932414175
    std_hessian: .nan
    range68:
    - 0.6671932414175
    - 0.6671932414175
  runout.pore_pressure.hydraulic_diffusivity:
    value: 0.0018363257413815698
    std_hessian: .nan
    range68:
    - 0.0017765257413815698
    - 0.0018961257413815699
  runout.pore_pressure.dilatancy_coefficient:
    value: 0.005197674008100001
    std_hessian: .nan
    range68:
    - 0.0051976740081
    - 0.005197674008100001
bounds:
  runout.pore_pressure.initial_ratio:
  - 0.5
  - 1.0
  runout.pore_pressure.hydraulic_diffusivity:
  - 1.0e-05
  - 0.003
  runout.pore_pressure.dilatancy_coefficient:
  - 0.0
  - 0.05
method: Nelder-Mead
scan_points: 8
table: evaluations.csv
uncertainty: 'std_hessian: sqrt(diag(2 s^2 H^-1)), s^2 = S_min / (N - p); range68:
  evaluated points with S - S_min <= s^2 chi2_p(0.683)'
at_optimum:
  s32_arrival_s: 3.8110012760052516
  s32_peak_m: 0.29393393957453295
  s32_peak_pore_pressure_kpa: 1.0798455815185783
  s66_arrival_s: 7.169577593186274
  s66_peak_m: 0.3325891595219937
  s66_peak_pore_pressure_kpa: 0.49504680541567103
  objective: 0.546545482220426
