# Default study scene: a synthetic valley that steepens, flattens and ends in a
# reservoir basin behind an embankment. The runout entrains the channel bed;
# the inlet gauge feeds the reservoir (MPS) stage.
name: valley
description: Synthetic valley with an erodible channel ending in a reservoir
terrain:
  source: valley_reservoir
  cell_size: 4.0
  length: 400.0
  width: 80.0
release:
  - name: head
    box: [20, 28, 50, 52]
    thickness: 2.0
erodible_bed:
  areas:
    - name: channel
      box: [60, 30, 280, 50]
      depth: 0.5
  friction_angle_deg: 28.0
  pore_pressure_ratio: 0.3
gauges:
  - name: inlet
    line: [[292, 0], [292, 80]]
runout:
  time: {end_time: 90.0, output_interval: 1.0}
reservoir:
  # The basin behind the embankment on the map, and a 2-D lab-scale section of it:
  # debris enters from the runout's inlet gauge hydrograph, Froude-scaled by 1:10.
  footprint: {box: [300, 0, 364, 80]}
  inlet_gauge: inlet
  slope_deg: 10.0
  water_level: 0.18
  source: {type: inflow, length_scale: 10.0}
  numerics: {l0: 0.04, dt: 0.00025, end_time: 5.0}
