scenes: [a]
study: granular_real
granular:
  slopes_deg: [25, 26, 27, 28]
  bases: [rough]
  flow_time_s: 8.0
  average_time_s: 2.0
