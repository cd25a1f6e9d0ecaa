scene: scene.yaml
calibration: calibrate.yaml
objective: 0.3767961146345168
residuals: 366
evaluations: 41
refinement: 'Nelder-Mead: Maximum number of function evaluations has been exceeded.;
  not converged: a Hessian point has S = 0.376796 < 0.380105; it is reported as the
  optimum, with the Hessian of the point before it'
parameters:
  runout.pore_pressure.initial_ratio:
    value: 0.40173164131969996
    std_hessian: .nan
    range68:
    - 0.3737316413197
    - 0.40173164131969996
  runout.pore_pressure.hydraulic_diffusivity:
    value: 0.00376894720882126
    std_hessian: .nan
    range68:
    - 0.0035691472088212597
    - 0.00396874720882126
  runout.friction.friction_angle_deg:
    value: 39.747906452934004
    std_hessian: .nan
    range68:
    - 39.307906452934006
    - 39.747906452934004
bounds:
  runout.pore_pressure.initial_ratio:
  - 0.3
  - 1.0
  runout.pore_pressure.hydraulic_diffusivity:
  - 1.0e-05
  - 0.01
  runout.friction.friction_angle_deg:
  - 20.0
  - 42.0
method: Nelder-Mead
scan_points: 8
table: evaluations.csv
uncertainty: 'std_hessian: sqrt(diag(2 s^2 H^-1)), s^2 = S_min / (N - p); range68:
  evaluated points with S - S_min <= s^2 chi2_p(0.683)'
at_optimum:
  s32_arrival_s: 4.048823671785426
  s32_peak_m: 0.12968938553193354
  s32_peak_pore_pressure_kpa: 0.9141494911857787
  s66_arrival_s: 6.677143630309717
  s66_peak_m: 0.08211071496236472
  s66_peak_pore_pressure_kpa: 0.6128641308621906
  objective: 0.3767961146345168
