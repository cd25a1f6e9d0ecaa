$schema: "https://json-schema.org/draft/2020-12/schema"
$id: terrain.schema.yaml
title: terrain, release, erodible bed and gauge blocks of a scene
$defs:
  box:
    type: array
    description: "[xmin, ymin, xmax, ymax] in metres (scene CRS)"
    items: {type: number}
    minItems: 4
    maxItems: 4
  geometry:
    description: An area given as exactly one of box, polygon (GeoJSON file) or raster.
    type: object
    properties:
      box: {$ref: "#/$defs/box"}
      polygon:
        type: string
        description: GeoJSON file (Polygon/MultiPolygon features, scene CRS)
      raster:
        type: string
        description: GeoTIFF/ASCII grid whose values are the thickness or depth in metres (0 outside)
    oneOf:
      - required: [box]
      - required: [polygon]
      - required: [raster]
  release_geometry:
    description: >
      A release area given as exactly one of box, polygon (GeoJSON file), raster or a named
      shape.
    type: object
    properties:
      box: {$ref: "#/$defs/box"}
      polygon:
        type: string
        description: GeoJSON file (Polygon/MultiPolygon features, scene CRS)
      raster:
        type: string
        description: GeoTIFF/ASCII grid whose values are the thickness in metres (0 outside)
      shape:
        enum: [usgs_hopper]
        description: >
          A named release shape that brings its own thickness (thickness is ignored).
          usgs_hopper (terrain source usgs_flume only): D-Claw's initial mass of the USGS
          gate-release experiments (Iverson et al. 2010) in the hopper behind the headgate,
          the bed-normal thickness rising linearly from 0 at s = -4.7 m to 0.830 m at
          s = -4.181 m and 1.629 m at s = -0.979 m (top of the 1.9 m vertical gate), then to
          0 at the gate (s = 0), s along the bed; across the 2 m channel; 9.90 m3 unless
          volume rescales it.
    oneOf:
      - required: [box]
      - required: [polygon]
      - required: [raster]
      - required: [shape]
  release_area:
    allOf: [{$ref: "#/$defs/release_geometry"}]
    type: object
    unevaluatedProperties: false
    properties:
      name: {type: string}
      thickness:
        type: number
        exclusiveMinimum: 0
        description: Initial flow thickness, m normal to the bed (box/polygon; ignored for raster and shape)
        default: 1.0
      volume:
        type: number
        exclusiveMinimum: 0
        description: If given, thickness is scaled so the release holds this volume (m3)
  structure:
    allOf: [{$ref: "#/$defs/geometry"}]
    type: object
    unevaluatedProperties: false
    description: >
      An obstacle (wall, dam, building) added to the elevation: a box or polygon of one height, or a
      raster of heights (m, 0 outside). Overlapping structures: the highest counts. The flow runs
      over it as over the terrain: it stops at a structure higher than its thickness plus its
      run-up u^2 / 2 g and overtops a lower one (docs/runout.md, "Structures").
    properties:
      name: {type: string}
      raster:
        type: string
        description: GeoTIFF/ASCII grid whose values are the structure's height in metres (0 outside)
      height:
        type: number
        exclusiveMinimum: 0
        description: Height above the ground, m vertical (box/polygon; a raster gives its own)
  erodible_area:
    allOf: [{$ref: "#/$defs/geometry"}]
    type: object
    unevaluatedProperties: false
    properties:
      name: {type: string}
      depth:
        type: number
        minimum: 0
        description: Erodible depth, m measured vertically (box/polygon; raster gives its own)
        default: 0.1
  erodible_bed:
    type: object
    additionalProperties: false
    required: [areas]
    description: Erodible bed layer and its Mohr-Coulomb strength.
    properties:
      areas:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/erodible_area"}
      friction_angle_deg:
        type: number
        minimum: 0
        maximum: 89
        default: 30.0
        description: Bed internal friction angle (degrees)
      cohesion:
        type: number
        minimum: 0
        default: 0.0
        description: Bed cohesion (Pa)
      pore_pressure_ratio:
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
        description: Basal pore pressure / total normal stress of the flow on the bed (-)
      density:
        type: number
        exclusiveMinimum: 0
        default: 2000.0
        description: Bulk density of the bed material (kg m-3)
  gauge:
    type: object
    additionalProperties: false
    required: [name, line]
    properties:
      name:
        type: string
        pattern: "^[A-Za-z0-9_]+$"
      line:
        type: array
        minItems: 2
        description: Polyline [[x0, y0], [x1, y1], ...] in metres across the flow path
        items:
          type: array
          items: {type: number}
          minItems: 2
          maxItems: 2
  terrain:
    type: object
    additionalProperties: false
    required: [source]
    properties:
      source:
        enum: [file, inclined_plane, usgs_flume, valley_reservoir]
        description: A raster file, or one of the synthetic generators.
      path:
        type: string
        description: "Raster file (GeoTIFF, ESRI ASCII grid with .prj, netCDF); source: file"
      variable:
        type: string
        description: Variable to read from a netCDF file (default the first 2-D one)
      extent:
        $ref: "#/$defs/box"
        description: Crop to [xmin, ymin, xmax, ymax] (m); default the whole raster
      cell_size:
        type: number
        exclusiveMinimum: 0
        x-default-by-source: {inclined_plane: 1.0, usgs_flume: 1.0, valley_reservoir: 1.0}
        description: Output cell size (m); default the raster's own for source file
      fill_max_cells:
        type: integer
        minimum: 0
        default: 25
        description: NODATA holes of at most this many cells are filled; larger ones are masked
      slope_deg:
        type: number
        minimum: 0
        maximum: 89
        default: 35.0
        description: "inclined_plane: slope angle (degrees), descending towards +x"
      length:
        type: number
        exclusiveMinimum: 0
        x-default-by-source: {inclined_plane: 100.0, usgs_flume: 110.0, valley_reservoir: 400.0}
        description: "Horizontal extent along x (m) of synthetic terrain"
      width:
        type: number
        exclusiveMinimum: 0
        x-default-by-source: {inclined_plane: 20.0, usgs_flume: 3.0, valley_reservoir: 80.0}
        description: "Extent along y (m) of synthetic terrain"
      structures:
        type: array
        items: {$ref: "#/$defs/structure"}
        description: Obstacles added to the elevation (recorded in terrain.nc as structure_height)
      origin:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
        default: [0.0, 0.0]
        description: Synthetic terrain's lower-left corner [x, y] (m)
      valley:
        type: object
        additionalProperties: false
        description: "valley_reservoir geometry"
        properties:
          upper_slope_deg: {type: number, minimum: 1, maximum: 60, default: 25.0, description: "slope of the upper valley (degrees)"}
          lower_slope_deg: {type: number, minimum: 0, maximum: 40, default: 10.0, description: "slope of the approach to the reservoir (degrees)"}
          break_x: {type: number, minimum: 0, default: 150.0, description: "x of the slope break (m from the upstream edge)"}
          side_slope_deg: {type: number, minimum: 0, maximum: 60, default: 20.0, description: "cross-valley side slope (degrees)"}
          basin_start_x: {type: number, minimum: 0, default: 300.0, description: "x where the reservoir basin floor begins (m)"}
          basin_depth: {type: number, minimum: 0, default: 3.0, description: "basin floor below the approach line (m)"}
          embankment_x: {type: number, minimum: 0, default: 360.0, description: "x of the embankment crest (m)"}
          crest_height: {type: number, minimum: 0, default: 5.0, description: "embankment crest above the basin floor (m)"}
          crest_width: {type: number, minimum: 0, default: 4.0, description: "embankment crest width (m)"}
          embankment_slope: {type: number, exclusiveMinimum: 0, default: 2.0, description: "embankment side slopes, horizontal:vertical"}
