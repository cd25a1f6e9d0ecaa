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
