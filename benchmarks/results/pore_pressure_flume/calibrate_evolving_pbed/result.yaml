scene: scene.yaml
calibration: calibrate.yaml
objective: 0.2847881452425876
residuals: 182
evaluations: 26
refinement: 'Nelder-Mead: Maximum number of function evaluations has been exceeded.'
parameters:
  runout.pore_pressure.initial_ratio:
    value: 0.5
    std_hessian: .nan
    range68:
    - 0.5
    - 0.5
  runout.pore_pressure.hydraulic_diffusivity:
    value: 0.003430244536935391
    std_hessian: .nan
    range68:
    - 0.0024929320369353916
    - 0.00374268203693539
bounds:
  runout.pore_pressure.initial_ratio:
  - 0.5
  - 1.0
  runout.pore_pressure.hydraulic_diffusivity:
  - 1.0e-06
  - 0.005
method: Nelder-Mead
scan_points: 8
table: evaluations.csv
uncertainty: 'std_hessian: sqrt(diag(2 s^2 H^-1)), s^2 = S_min / (N - p); range68:
  evaluated points with S - S_min <= s^2 chi2_p(0.683)'
at_optimum:
  s32_arrival_s: 3.8824785030993945
  s32_peak_m: 0.14949318253381572
  s32_peak_pore_pressure_kpa: 1.129595262956053
  s66_arrival_s: 6.380509858309649
  s66_peak_m: 0.09503716410376944
  s66_peak_pore_pressure_kpa: 0.7213809189709377
  objective: 0.2847881452425876
