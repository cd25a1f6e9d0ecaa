$schema: "https://json-schema.org/draft/2020-12/schema"
$id: config.schema.yaml
title: dfpipe study config (config/config.yaml)
type: object
additionalProperties: false
required: [scenes]
properties:
  study:
    type: string
    default: study
    description: >
      Study name, used as the report title; in lower case with runs of other characters as '_' it
      names the folder of the study's own outputs, results/<study>/ (report, rheology, capture)
  scenes:
    type: array
    minItems: 1
    items: {type: string, pattern: "^[A-Za-z0-9_][A-Za-z0-9_.-]*$"}
    description: >-
      Scene names; each is the file <scene_dir>/<name>.yaml and the folder results/<name>/ (letters,
      digits, '_', '.', '-', not starting with '.': no '..' and no path separator)
  scene_dir:
    type: string
    default: config/scenes
    description: Folder holding the scene files
  numba_cache_dir:
    type: string
    minLength: 1
    description: >-
      Folder of the compiled numba kernels (path; no default: NUMBA_CACHE_DIR from the environment,
      else ~/.cache/dfpipe/numba). Exported as NUMBA_CACHE_DIR to every job, quoted for the shell;
      dfpipe expands $USER, $TMPDIR and ~ in it on the node running the job (no shell
      evaluates it); relative to the working directory. A shared
      folder is compiled once for all nodes of one CPU type, a node-local one once per node
      (docs/performance.md)
  rheology:
    $ref: rheology.schema.yaml
  granular:
    $ref: granular.schema.yaml
  capture:
    $ref: capture.schema.yaml
  resolution_check:
    type: boolean
    default: false
    description: >-
      Run the runout resolution check (the scene's resolution_check block, else its defaults: cell size
      and particle spacing halved, tolerance 0.1) for every scene of the study; a scene's own block
      with enabled false opts out. Off in the quick default study, on in config/full_study.yaml
  report:
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled: {type: boolean, default: true, description: "write results/<study>/report.html"}
      benchmarks_dir: {type: string, default: benchmarks/results, description: "folder of benchmark tables to include"}
      benchmarks:
        enum: [summary, full, none]
        default: summary
        description: >-
          How the solvers' validation appears: summary (a table with one row per solver in the report, the full
          benchmark pages in validation.html beside it), full (every benchmark page in the report itself), none
