# The reservoir abstract's full design (Kinuwa, Shibata & Nishimura): 3 tau_B x 3 eta_B x
# 3 slopes x 3 water levels = 81 reservoir cases at the abstract's resolution (l0 = 0.04 m,
# dt = 2.5e-4 s, set in the reservoir_lab scene), response surfaces and Monte Carlo capture
# rates at theta = 10 degrees. Run: snakemake --cores 2 --configfile config/full_study.yaml
# (merged onto config/config.yaml: lists and values given here replace the default study's).
study: dfpipe full study (reservoir abstract, 81-point design)
scenes:
  - reservoir_lab
capture:
  scene: reservoir_lab
  design:
    type: full_factorial
    factors:
      tau_B: [3.0, 15.0, 60.0]        # Pa (abstract)
      eta_B: [0.01, 0.3, 10.0]        # Pa s (abstract)
      slope_deg: [5.0, 10.0, 15.0]    # degrees (not given in the abstract; centred on its fixed 10)
      water_level: [0.11, 0.18, 0.25] # m (abstract)
  models: [linear, log, linear_interactions, log_interactions]
  allow_extrapolation: false
  montecarlo:
    samples: 131072
    sampler: sobol
    seed: 20240601
    slope_deg: 10.0
    water_levels: [0.11, 0.18, 0.25]
    truncate_to_box: true
