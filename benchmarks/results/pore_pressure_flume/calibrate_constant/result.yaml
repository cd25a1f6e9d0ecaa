scene: scene.yaml
calibration: calibrate.yaml
objective: 0.14179997413438733
residuals: 184
evaluations: 19
refinement: 'Nelder-Mead: Maximum number of function evaluations has been exceeded.'
parameters:
  runout.friction.friction_angle_deg:
    value: 24.972398132080002
    std_hessian: 0.13019525871702933
    range68:
    - 24.972398132080002
    - 24.972398132080002
bounds:
  runout.friction.friction_angle_deg:
  - 12.0
  - 32.0
method: Nelder-Mead
scan_points: 8
table: evaluations.csv
uncertainty: 'std_hessian: sqrt(diag(2 s^2 H^-1)), s^2 = S_min / (N - p); range68:
  evaluated points with S - S_min <= s^2 chi2_p(0.683)'
at_optimum:
  s32_arrival_s: 4.101639601813791
  s32_peak_m: 0.1379133633867165
  s66_arrival_s: 6.920746079108048
  s66_peak_m: 0.08887434676140228
  objective: 0.14179997413438733
