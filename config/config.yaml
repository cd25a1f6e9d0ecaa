# Default study: the chain on one small synthetic scene (see README.md).
study: dfpipe default study
scenes:
  - valley
scene_dir: config/scenes
rheology:
  data: resources/rheology/atami_synthetic_viscometer.csv
  geometry: {bob_radius_mm: 3.947, cup_radius_mm: 11.447, immersed_length_mm: 60.0}
  fit_on: couette
  c_v: {distribution: truncated_normal, mean: 0.41, sd: 0.01}
  samples: 10000
  seed: 20240601
  compare_presets: [glenwood_4, aspen_natural_soil]
