# The full design of Shibata, Kinuwa & Nishimura (2026): 3 tau_B x 3 eta_B x
# 3 slopes x 3 water levels = 81 reservoir cases at their resolution (l0 = 0.04 m,
# dt = 2.5e-4 s, set in the reservoir_lab scene), response surfaces and Monte Carlo capture
# rates at theta = 10 degrees, (tau_B, eta_B) drawn from the rheology stage's joint samples.
# Run: snakemake --cores 2 --configfile config/full_study.yaml
# (Snakemake then reads this file instead of config/config.yaml, so it is complete on its own).
study: dfpipe full study (reservoir abstract, 81-point design)
scenes:
  - reservoir_lab
scene_dir: config/scenes
resolution_check: true  # the runout at half the cell size and particle spacing (docs/runout.md)
rheology:  # as in config/config.yaml: the Atami example viscometer data
  data: resources/rheology/atami_synthetic_viscometer.csv
  geometry: {bob_radius_mm: 3.947, cup_radius_mm: 11.447, immersed_length_mm: 60.0}
  fit_on: couette
  c_v: {distribution: truncated_normal, mean: 0.41, sd: 0.01}
  samples: 10000
  seed: 20240601
capture:
  scene: reservoir_lab
  design:
    type: full_factorial
    factors:
      tau_B: [3.0, 15.0, 60.0]        # Pa (Shibata et al. 2026)
      eta_B: [0.01, 0.3, 10.0]        # Pa s (Shibata et al. 2026)
      slope_deg: [5.0, 10.0, 15.0]    # degrees (not given by Shibata et al. 2026; centred on their fixed 10)
      water_level: [0.11, 0.18, 0.25] # m (Shibata et al. 2026)
  models: [linear, log, linear_interactions, log_interactions]
  allow_extrapolation: false
  montecarlo:
    samples: 131072
    sampler: sobol
    seed: 20240601
    slope_deg: 10.0
    water_levels: [0.11, 0.18, 0.25]
    truncate_to_box: true
