scene: scene.yaml
calibration: calibrate.yaml
objective: 0.3725750821711036
residuals: 366
evaluations: 27
refinement: 'Nelder-Mead: Maximum number of function evaluations has been exceeded.;
  not converged: a Hessian point has S = 0.372575 < 0.374813; it is reported as the
  optimum, with the Hessian of the point before it'
parameters:
  runout.pore_pressure.initial_ratio:
    value: 0.37501783334079997
    std_hessian: .nan
    range68:
    - 0.37501783334079997
    - 0.4030178333408
  runout.pore_pressure.hydraulic_diffusivity:
    value: 0.0028794886850339206
    std_hessian: .nan
    range68:
    - 0.0024798886850339206
    - 0.0028794886850339206
bounds:
  runout.pore_pressure.initial_ratio:
  - 0.3
  - 1.0
  runout.pore_pressure.hydraulic_diffusivity:
  - 1.0e-05
  - 0.01
method: Nelder-Mead
scan_points: 8
table: evaluations.csv
uncertainty: 'std_hessian: sqrt(diag(2 s^2 H^-1)), s^2 = S_min / (N - p); range68:
  evaluated points with S - S_min <= s^2 chi2_p(0.683)'
at_optimum:
  s32_arrival_s: 4.129986626977914
  s32_peak_m: 0.12119996180674639
  s32_peak_pore_pressure_kpa: 0.8372500145928055
  s66_arrival_s: 6.811568223975538
  s66_peak_m: 0.07745408261995056
  s66_peak_pore_pressure_kpa: 0.5610896047915311
  objective: 0.3725750821711036
