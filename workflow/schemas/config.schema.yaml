$schema: "https://json-schema.org/draft/2020-12/schema"
title: bcead workflow configuration
description: >
  Configuration of the bcead Snakemake workflow (config/config.yaml). Every property has a
  description and, unless it is required, a default; config/README.md explains each key.
type: object
additionalProperties: false

properties:
  mirror:
    description: >
      Local folder laid out like the upstream repositories (<mirror>/<repository>/<path>), used
      before any download. null = the BCEAD_DATA_MIRROR environment variable, else no mirror.
    type: [string, "null"]
    default: null
  registry:
    description: The dataset registry TSV (repository, path, pinned URL, git blob SHA-1, size).
    type: string
    default: config/datasets.tsv
  fetch:
    description: How public files are obtained.
    type: object
    additionalProperties: false
    default: {}
    properties:
      timeout_s:
        description: Network timeout per download operation, s.
        type: number
        exclusiveMinimum: 0
        default: 60
      retries:
        description: Download attempts per file.
        type: integer
        minimum: 1
        default: 3
      check_before_run:
        description: >
          Before any job runs (not on dry runs), check that every file the requested targets
          must download is present, mirrored or reachable, and stop with the list of missing
          files and the remedies otherwise.
        type: boolean
        default: true
      probe_network:
        description: >
          Let that check probe the network once (a few seconds); false counts the network as
          unreachable.
        type: boolean
        default: true
  estimators:
    description: >
      Estimators run on every dataset (unless a dataset lists its own): names and groups (paper,
      extended), run and tabulated in registry order.
    type: array
    items: {$ref: "#/$defs/estimator"}
    minItems: 1
    uniqueItems: true
    default: [paper]
  settings:
    description: >
      Estimation settings (bcead.settings) shared by every dataset, e.g. {bce: {max_iterations:
      20}}; a dataset's own settings are merged over these. Checked against bcead.settings at
      parse time.
    type: object
    default: {}
  evaluation:
    description: Comparison with the reference trajectory.
    type: object
    additionalProperties: false
    default: {}
    properties:
      tolerance_s:
        description: >
          Estimate and reference epochs are paired when their times differ by less than this,
          s; every such pair is kept (the authors' 10 ms).
        type: number
        exclusiveMinimum: 0
        default: 0.01
  report:
    description: Formats of tables and figures.
    type: object
    additionalProperties: false
    default: {}
    properties:
      decimals:
        description: Decimal places of the readable tables (Markdown, LaTeX), as in the paper.
        type: integer
        minimum: 0
        maximum: 9
        default: 2
      csv_decimals:
        description: Decimal places of the machine-readable CSV tables and figure data.
        type: integer
        minimum: 0
        maximum: 12
        default: 3
      dpi:
        description: Resolution of PNG figures, dots per inch.
        type: integer
        minimum: 50
        default: 150
      trace_estimators:
        description: Draw each estimator's trajectory on the ground traces (else the reference only).
        type: boolean
        default: true
      max_scatter_points:
        description: >
          Most measurements drawn per scatter panel (a fixed-seed subsample keeps large collects
          readable and the figures small); the figure data CSV summarises all of them.
        type: integer
        minimum: 100
        default: 20000
  compute:
    description: >
      Threads and resources per rule group (used locally and by cluster executors such as
      slurm); runtime in minutes, memory in MB.
    type: object
    additionalProperties: false
    default: {}
    properties:
      light: {$ref: "#/$defs/compute", default: {}, description: "fetch, settings, evaluate, tables, figures"}
      simulate: {$ref: "#/$defs/compute", default: {}, description: "replay / demo simulation"}
      observations: {$ref: "#/$defs/compute", default: {}, description: "observation table building"}
      estimate: {$ref: "#/$defs/compute", default: {}, description: "one estimator on one dataset"}
  targets:
    description: >
      Named target -> the datasets it builds. 'all' is the default target; each name becomes a
      rule (snakemake --cores 2 <name>), as does each dataset name.
    type: object
    additionalProperties:
      type: array
      items: {type: string}
      uniqueItems: true
    default: {}
  datasets:
    description: >
      Dataset name -> its definition (bcead.datasets.Dataset; generated schema
      dataset.schema.yaml, reference in config/README.md).
    type: object
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties: {$ref: "dataset.schema.yaml#/$defs/dataset"}
    default: {}

$defs:
  estimator:
    description: >
      An estimator (a key of bcead.estimators.ESTIMATORS) or a group of them (paper, extended);
      checked against the registry when the workflow is parsed, so the schema does not list them.
    type: string
    minLength: 1

  compute:
    type: object
    additionalProperties: false
    default: {}
    properties:
      threads:
        description: Threads the rule's job may use.
        type: integer
        minimum: 1
        default: 1
      mem_mb:
        description: Memory of one job, MB.
        type: integer
        minimum: 1
        default: 2000
      runtime:
        description: Wall-time limit of one job, minutes (cluster executors).
        type: integer
        minimum: 1
        default: 30
