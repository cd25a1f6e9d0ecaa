scene: scene.yaml
calibration: calibrate.yaml
objective: 0.5709272832480803
residuals: 366
evaluations: 41
refinement: 'Nelder-Mead: Maximum number of function evaluations has been exceeded.;
  not converged: a Hessian point has S = 0.570927 < 0.582804; it is reported as the
  optimum, with the Hessian of the point before it'
parameters:
  runout.pore_pressure.initial_ratio:
    value: 0.9310669105455001
    std_hessian: .nan
    range68:
    - 0.9310669105455001
    - 0.9310669105455001
  runout.pore_pressure.hydraulic_diffusivity:
    value: 0.0025766928680731184
    std_hessian: .nan
    range68:
    - 0.0025766928680731184
    - 0.0025766928680731184
  runout.friction.manning_n:
    value: 0.0395768001818
    std_hessian: .nan
    range68:
    - 0.0395768001818
    - 0.0395768001818
bounds:
  runout.pore_pressure.initial_ratio:
  - 0.5
  - 1.0
  runout.pore_pressure.hydraulic_diffusivity:
  - 1.0e-06
  - 0.003
  runout.friction.manning_n:
  - 0.0
  - 0.1
method: Nelder-Mead
scan_points: 8
table: evaluations.csv
uncertainty: 'std_hessian: sqrt(diag(2 s^2 H^-1)), s^2 = S_min / (N - p); range68:
  evaluated points with S - S_min <= s^2 chi2_p(0.683)'
at_optimum:
  s32_arrival_s: 4.011183333815833
  s32_peak_m: 0.4258509827319085
  s32_peak_pore_pressure_kpa: 5.1673099154425275
  s66_arrival_s: 8.340782342715888
  s66_peak_m: 0.22811150230365015
  s66_peak_pore_pressure_kpa: 2.2697608577000623
  objective: 0.5709272832480803
