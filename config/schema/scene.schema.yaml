$schema: "https://json-schema.org/draft/2020-12/schema"
$id: scene.schema.yaml
title: dfpipe scene
description: >
  One debris-flow scene. A scene leaves out the blocks it does not need
  (erodible_bed, gauges, reservoir); the workflow then runs no job for them.
  Every key, unit and default is documented in docs/scenes.md.
type: object
additionalProperties: false
required: [terrain]
anyOf:
  - required: [release]
  - required: [inflow]
properties:
  name:
    type: string
    pattern: "^[A-Za-z0-9_.-]+$"
    description: Scene name (default the file stem); outputs land in results/<name>/.
  description:
    type: string
  crs:
    type: string
    description: >
      Coordinate reference system (EPSG code like "EPSG:6670", or WKT). For a file
      with no CRS it is the CRS assumed; for a geographic file it is the target of
      reprojection (default its UTM zone); for synthetic terrain it is attached.
  terrain:
    $ref: terrain.schema.yaml#/$defs/terrain
  release:
    type: array
    minItems: 1
    description: >
      Release areas; each gets an initial flow thickness (m, normal to the bed). Required unless
      the scene has an inflow.
    items:
      $ref: terrain.schema.yaml#/$defs/release_area
  inflow:
    $ref: inflow.schema.yaml
  erodible_bed:
    $ref: terrain.schema.yaml#/$defs/erodible_bed
  gauges:
    type: array
    items:
      $ref: terrain.schema.yaml#/$defs/gauge
  runout:
    $ref: runout.schema.yaml
    default: {}  # every scene runs the runout, so its defaults are always filled
  reservoir:
    $ref: reservoir.schema.yaml
  ensemble:
    $ref: ensemble.schema.yaml
  resolution_check:
    type: object
    additionalProperties: false
    description: >
      Rerun the runout with the terrain cell size and the particle spacing divided by `factor`
      (rules terrain_refined, runout_refined, resolution_check) and report how far the reach,
      inundated area, peak thickness, speed and pressure (maps and largest values) and the gauge
      series move, with both run times (results/<scene>/resolution/check.yaml, docs/runout.md,
      "Resolution check"). A scene without this block, or with enabled false, runs none of it.
    properties:
      enabled:
        type: boolean
        default: true
        description: Run the check (false keeps the block but runs nothing)
      factor:
        type: integer
        minimum: 2
        maximum: 4
        default: 2
        description: Refinement factor of the cell size and the particle spacing (-)
      tolerance:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.1
        description: >
          Largest relative change (-) of each checked value for the coarse run to count as within
          its resolution limit (e.g. 0.1: reach, area and peaks within 10 %)
      inundation_thickness:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: Peak flow thickness (m) above which a cell counts as inundated (area and reach)
  calibrate:
    type: object
    additionalProperties: false
    required: [file]
    description: >
      Calibrate this scene's runout in the workflow (docs/calibrate.md): one job per scan point
      (rule calibrate_point), then one job that refines from them and writes
      results/<scene>/calibrate/result.yaml and evaluations.csv. A scene without this block runs
      no calibration job.
    properties:
      file:
        type: string
        description: >
          Calibration YAML (config/schema/calibrate.schema.yaml: parameters, bounds,
          observations), as given if it exists, else relative to the scene file.
