$schema: "https://json-schema.org/draft/2020-12/schema"
$id: inflow.schema.yaml
title: inflow hydrographs of a scene
description: >
  Inflow lines: each releases the discharge of its hydrograph CSV over time as rows of particles
  (docs/runout.md, "Inflow hydrograph"). A scene needs a release, an inflow, or both.
type: array
minItems: 1
items:
  type: object
  additionalProperties: false
  required: [hydrograph, line]
  properties:
    name:
      type: string
      pattern: "^[A-Za-z0-9_]+$"
    hydrograph:
      type: string
      description: >
        CSV file (as given if it exists, else relative to the scene file) with a header line and the
        columns time_s (s since release, strictly increasing, >= 0), discharge_m3_s (m3 s-1 through
        the whole line, >= 0; linear between rows) and optionally velocity_m_s (m s-1, >= 0: the speed
        of the material leaving the line; default the critical-flow speed (g q)^(1/3) of the
        discharge per metre of line q)
    line:
      type: array
      minItems: 2
      description: >
        Polyline [[x0, y0], [x1, y1], ...] in metres over valid terrain; the material leaves it
        towards its right-hand side (walking from the first point to the last), like a gauge's
        positive discharge
      items:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
