$schema: "https://json-schema.org/draft/2020-12/schema"
$id: calibrate.schema.yaml
title: calibration file of `dfpipe calibrate`
description: >
  Which runout parameters to fit, within which bounds, to which observations. See
  docs/calibrate.md.
type: object
additionalProperties: false
required: [parameters, observations]
properties:
  parameters:
    type: object
    minProperties: 1
    description: >
      Dotted scene keys (runout.* or erodible_bed.* except areas, e.g.
      runout.friction.manning_n, runout.friction.voellmy_mu, runout.friction.tau_y_pa) mapped to
      their [lower, upper] bounds, in the key's own unit.
    additionalProperties:
      type: array
      items: {type: number}
      minItems: 2
      maxItems: 2
  observations:
    type: object
    additionalProperties: false
    minProperties: 1
    description: At least one of gauges and mask.
    properties:
      gauges:
        type: string
        description: >
          CSV of observed gauge series: columns gauge (a scene gauge name), time_s (s),
          thickness_m (m, normal to the bed), optional weight (-, default 1), optional
          pore_pressure_kpa (kPa, basal pore-fluid pressure; empty cells: none at that row).
      mask:
        type: string
        description: >
          GeoTIFF of the observed inundated area (cells > 0), resampled (nearest) onto the
          runout grid; compared with peak_flow_thickness > threshold_m.
  weights:
    type: object
    additionalProperties: false
    default: {}
    properties:
      thickness:
        type: number
        minimum: 0
        default: 1.0
        description: Weight of the thickness misfit (-).
      arrival:
        type: number
        minimum: 0
        default: 1.0
        description: Weight of the arrival-time misfit (-).
      area:
        type: number
        minimum: 0
        default: 1.0
        description: Weight of the area misfit (FP + FN) / observed area (-).
      pore_pressure:
        type: number
        minimum: 0
        default: 1.0
        description: >
          Weight of the basal pore-pressure misfit (-), at the rows with pore_pressure_kpa,
          against the runout's gauge_pore_pressure.
  threshold_m:
    type: number
    exclusiveMinimum: 0
    default: 0.01
    description: Thickness (m) that counts as arrival and as inundated.
  scan_points:
    type: integer
    minimum: 1
    default: 16
    description: Sobol points of the scan (rounded up to a power of 2).
  method:
    enum: [Nelder-Mead, Powell, L-BFGS-B]
    default: Nelder-Mead
    description: Bounded refinement of scipy.optimize.minimize from the best scan point.
  max_evaluations:
    type: integer
    minimum: 0
    default: 40
    description: Runouts the refinement may spend (0 = scan only).
  max_restarts:
    type: integer
    minimum: 0
    maximum: 10
    default: 3
    description: Times the refinement (another max_evaluations runouts) and the Hessian are redone from a Hessian point lower than the optimum found (0 = never; the result then says "not converged").
  hessian_step:
    type: number
    exclusiveMinimum: 0
    maximum: 0.25
    default: 0.02
    description: Step of the finite-difference Hessian, as a fraction of each range (-).
  seed:
    type: integer
    default: 0
    description: Seed of the scrambled Sobol sequence.
