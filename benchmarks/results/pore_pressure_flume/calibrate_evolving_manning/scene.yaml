name: flume_gate_release
terrain:
  source: usgs_flume
  cell_size: 0.2
  length: 110.0
  width: 3.0
  fill_max_cells: 25
  slope_deg: 35.0
  origin:
  - 0.0
  - 0.0
release:
- name: hopper
  shape: usgs_hopper
  volume: 10.0
  thickness: 1.0
gauges:
- name: s2
  line:
  - - 1.714334601404347
    - -0.5
  - - 1.714334601404347
    - 2.5
- name: s32
  line:
  - - 27.429353622470014
    - -0.5
  - - 27.429353622470014
    - 2.5
- name: s66
  line:
  - - 56.57304184633485
    - -0.5
  - - 56.57304184633485
    - 2.5
- name: s90
  line:
  - - 78.59236050023931
    - -0.5
  - - 78.59236050023931
    - 2.5
runout:
  density: 2000.0
  friction:
    model: manning_coulomb
    manning_n: 0.0
    friction_angle_deg: 40.0
    pore_pressure_ratio: 0.0
    voellmy_mu: 0.15
    voellmy_xi: 500.0
    tau_y_pa: 500.0
    eta_b_pa_s: 50.0
    bingham_law: approximate
    bingham_statistic: median
  earth_pressure:
    model: rankine
    internal_friction_angle_deg: 8.0
    k: 1.0
  particles:
    spacing: 0.2
    target_count: 3000
    smoothing_factor: 1.3
    smoothing_length_from: number_density
    max_smoothing_ratio: 2.0
    min_smoothing_ratio: 0.5
    split_volume_ratio: 2.0
    split_area_ratio: 0.0
    split_stretch_ratio: 1.05
    split_ahead_ratio: 1.05
    min_split_volume_ratio: 0.0625
    max_particles: 1000000
  time:
    end_time: 18.0
    output_interval: 0.1
    cfl: 0.3
    max_dt: 0.5
    max_steps: 500000
  stop_at_rest:
    enabled: true
    min_time: 18.0
    kinetic_energy_ratio: 0.01
  gravity: 9.81
  entrainment:
    basal_velocity_factor: 1.0
    min_speed: 0.1
  pore_pressure:
    model: evolving
    initial_ratio: 0.8
    hydraulic_diffusivity: 0.001
  depth_iterations: 3
  depth_tolerance: 0.001
  viscosity_alpha: 1.0
  curvature: true
  min_thickness: 0.0001
  max_speed: 150.0
  arrival_threshold: 0.01
  progress_interval: 10.0
