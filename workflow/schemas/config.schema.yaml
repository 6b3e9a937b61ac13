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
  variants:
    description: >
      Named settings overlays any dataset may run an estimator under (bcead.variants): a run
      ESTIMATOR@VARIANT (or GROUP@VARIANT) in a dataset's estimators runs that estimator with
      the variant's settings merged over the dataset's, with its own run files and table column.
      Each entry is {settings: {...bcead.settings keys}, description: ...}; checked by the
      library when the workflow is parsed.
    type: object
    default: {}
    propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [settings]
      properties:
        settings:
          description: estimation settings (bcead.settings keys) merged over the dataset's.
          type: object
        description:
          description: what the variant changes and why.
          type: string
          default: ""
  protocols:
    description: >
      Dev/test protocols (bcead.protocols): name -> {candidates, criterion, splits, description};
      each is a target of its name (results/<name>.{csv,md,tex} and the summary of its datasets).
      Checked by the library when the workflow is parsed.
    type: object
    default: {}
    propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
    additionalProperties: {type: object}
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
      bootstrap:
        description: >
          Moving-block bootstrap of each dataset's per-epoch errors (bcead.evaluate.bootstrap):
          the intervals, paired differences and best sets of every target's summary. Keys and
          defaults are those of bcead.evaluate.bootstrap.BootstrapSettings (a test keeps them
          equal).
        type: object
        additionalProperties: false
        default: {}
        properties:
          resamples:
            description: Number of bootstrap resamples.
            type: integer
            minimum: 100
            default: 2000
          level:
            description: Level of every interval (two-sided percentile interval).
            type: number
            minimum: 0.5
            maximum: 0.999
            default: 0.95
          seed:
            description: Seed of the resampling (numpy default_rng); fixed, so that the tables
              are deterministic.
            type: integer
            minimum: 0
            default: 0
          block:
            description: Block length, epochs; null = the Politis-White rule (Patton, Politis
              and White 2009 correction) on the runs' error series, the largest over the runs.
            type: [integer, "null"]
            minimum: 1
            default: null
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
      detail_estimators:
        description: >
          Estimators drawn in the per-epoch figures of each dataset (horizontal error over time
          with the satellites they keep, residuals vs elevation and C/N0), those the dataset
          runs; none of them: its first. Names or groups of bcead.estimators, any spelling.
        type: array
        items: {type: string}
        default: [l2, bce-ad]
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
      Dataset name -> its definition (bcead.datasets.Dataset; $defs/dataset is generated,
      reference in config/README.md).
    type: object
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties: {$ref: "#/$defs/dataset"}
    default: {}

$defs:
  estimator:
    description: >
      An estimator (a key of bcead.estimators.ESTIMATORS) or a group of them (paper, extended),
      optionally under a variant (ESTIMATOR@VARIANT, GROUP@VARIANT); checked against the
      registry and the variants when the workflow is parsed, so the schema does not list them.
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

  # BEGIN dataset: generated from bcead.datasets by `python -m bcead.docs.datasets --write`
  dataset:
    description: One dataset (bcead.datasets.Dataset); see config/README.md.
    type: object
    additionalProperties: false
    required:
    - kind
    properties:
      kind:
        description: dataset kind (bcead.datasets.KINDS)
        type: string
        enum:
        - rinex
        - wvu-rinex
        - wvu-gtsam
        - smartloc
        - smartloc-rtk
        - chemnitz
        - urbannav
        - replay
        - demo
      title:
        description: title of its tables and figures; null = from the name (replay and demo titles always
          say so)
        type:
        - string
        - 'null'
        default: null
      group:
        description: results sub-folder (results/<group>/<name>/); null = the kind's
        type:
        - string
        - 'null'
        pattern: ^[a-z][a-z0-9_-]*$
        default: null
      files:
        description: 'The dataset''s files (replay: reference, nav, sp3 and dcb feed the simulator).'
        type: object
        additionalProperties: false
        properties:
          obs:
            description: observation file (RINEX, .gtsam / _w_ss.gtsam, smartLoc input)
            anyOf:
            - oneOf:
              - type: string
                minLength: 1
              - type: object
                additionalProperties: false
                required:
                - repository
                - path
                properties:
                  repository:
                    type: string
                    minLength: 1
                    description: registry repository, e.g. wvu-gnssdata
                  path:
                    type: string
                    minLength: 1
                    description: path inside it, e.g. truth/drive_1.xyz
              - type: object
                additionalProperties: false
                required:
                - embedded
                properties:
                  embedded:
                    type: string
                    description: name of a file embedded in the package (bcead.data.embedded.embedded_names)
            - type: 'null'
            default: null
          nav:
            description: RINEX broadcast navigation file
            anyOf:
            - oneOf:
              - type: string
                minLength: 1
              - type: object
                additionalProperties: false
                required:
                - repository
                - path
                properties:
                  repository:
                    type: string
                    minLength: 1
                    description: registry repository, e.g. wvu-gnssdata
                  path:
                    type: string
                    minLength: 1
                    description: path inside it, e.g. truth/drive_1.xyz
              - type: object
                additionalProperties: false
                required:
                - embedded
                properties:
                  embedded:
                    type: string
                    description: name of a file embedded in the package (bcead.data.embedded.embedded_names)
            - type: 'null'
            default: null
          sp3:
            description: SP3 precise orbits and clocks (optional)
            anyOf:
            - oneOf:
              - type: string
                minLength: 1
              - type: object
                additionalProperties: false
                required:
                - repository
                - path
                properties:
                  repository:
                    type: string
                    minLength: 1
                    description: registry repository, e.g. wvu-gnssdata
                  path:
                    type: string
                    minLength: 1
                    description: path inside it, e.g. truth/drive_1.xyz
              - type: object
                additionalProperties: false
                required:
                - embedded
                properties:
                  embedded:
                    type: string
                    description: name of a file embedded in the package (bcead.data.embedded.embedded_names)
            - type: 'null'
            default: null
          dcb:
            description: 'CODE DCB files (P1-C1, P1-P2): code biases with precise clocks (RINEX, replay)'
            type: array
            items:
              oneOf:
              - type: string
                minLength: 1
              - type: object
                additionalProperties: false
                required:
                - repository
                - path
                properties:
                  repository:
                    type: string
                    minLength: 1
                    description: registry repository, e.g. wvu-gnssdata
                  path:
                    type: string
                    minLength: 1
                    description: path inside it, e.g. truth/drive_1.xyz
              - type: object
                additionalProperties: false
                required:
                - embedded
                properties:
                  embedded:
                    type: string
                    description: name of a file embedded in the package (bcead.data.embedded.embedded_names)
            default: []
          reference:
            description: the reference trajectory (not needed by demo datasets)
            anyOf:
            - oneOf:
              - type: string
                minLength: 1
              - type: object
                additionalProperties: false
                required:
                - repository
                - path
                properties:
                  repository:
                    type: string
                    minLength: 1
                    description: registry repository, e.g. wvu-gnssdata
                  path:
                    type: string
                    minLength: 1
                    description: path inside it, e.g. truth/drive_1.xyz
              - type: object
                additionalProperties: false
                required:
                - embedded
                properties:
                  embedded:
                    type: string
                    description: name of a file embedded in the package (bcead.data.embedded.embedded_names)
            - type: 'null'
            default: null
        default: {}
      reference_format:
        description: 'format of files.reference: xyz (''sow X Y Z'', GPS seconds of week, ECEF m; WVU
          truth) or smartloc (libRSF ground truth); null = the kind''s'
        type:
        - string
        - 'null'
        enum:
        - xyz
        - smartloc
        - null
        default: null
      static_reference:
        description: 'the known ECEF position X, Y, Z of a static receiver (a surveyed station): every
          epoch is scored against it (bcead evaluate --static-reference), instead of a files.reference
          trajectory; real data only [m]'
        type:
        - array
        - 'null'
        items:
          type: number
        minItems: 3
        maxItems: 3
        default: null
      nominal:
        description: 'fixed nominal point of the paper model, ECEF X, Y, Z; required with mode paper unless
          the table is a .gtsam file [m] (source: [BCE] examples/rnx_2_gtsam.cpp)'
        type:
        - array
        - 'null'
        items:
          type: number
        minItems: 3
        maxItems: 3
        default: null
      mode:
        description: 'measurement model: paper (the authors'' linear model at the nominal point) or standard
          (physically correct, any dataset); written to the settings as model.mode'
        type: string
        enum:
        - paper
        - standard
        default: standard
      observations:
        description: 'replay / demo: which simulated file the estimators read, rinex (through the measurement
          model) or gtsam (the authors'' _w_ss layout)'
        type: string
        enum:
        - rinex
        - gtsam
        default: rinex
      simulation:
        description: 'replay / demo: name of the simulation (resources/simulations/<name>/), shared by
          datasets that give it the same kind, variant, seed, replay and files; null = the dataset name'
        type:
        - string
        - 'null'
        pattern: ^[A-Za-z][A-Za-z0-9_]*$
        default: null
      variant:
        description: 'replay / demo: lq (degraded tracking, as the paper''s software receiver) or hq'
        type: string
        enum:
        - lq
        - hq
        default: lq
      seed:
        description: 'replay / demo: random seed of the simulation'
        type: integer
        minimum: 0
        default: 1
      replay:
        description: Everything a replay depends on besides its inputs, variant and seed.
        type: object
        additionalProperties: false
        properties:
          mask_deg:
            description: elevation mask of the replayed receiver [deg]
            type: number
            minimum: 0.0
            maximum: 90.0
            default: 10.0
          fill_gaps_s:
            description: 'record receiver epochs through gaps of the reference up to this long (0: the
              reference''s epochs, its gaps kept) [s] (source: docs/replay.md)'
            type: number
            minimum: 0.0
            default: 0.0
          persistent_code_bias_m:
            description: 'standard deviation of an optional per-satellite persistent code error of the
              receiver (0: none) [m] (source: docs/replay.md, ''Persistent code errors'')'
            type: number
            minimum: 0.0
            default: 0.0
          persistent_code_bias_corr_s:
            description: 'its correlation time (first-order Gauss-Markov per satellite) [s] (source: docs/replay.md)'
            type: number
            minimum: 1.0e-09
            default: 1800.0
          ionosphere:
            description: 'true ionospheric delay, + in the code and - in the phase: ''residual'' (the
              broadcast Klobuchar delay times 1 + r, bcead.replay.atmosphere_residual), ''klobuchar''
              (exactly the broadcast model: no residual ionosphere) or ''none'' (no ionospheric delay);
              the other two are diagnostics, every random stream drawn as by default (source: docs/bce-vs-l2.md)'
            type: string
            enum:
            - residual
            - klobuchar
            - none
            default: residual
          dual_frequency:
            description: 'also record the L1 P(Y) code and the L2 code and phase (RINEX P1 P2 L2) of a
              geodetic receiver: the ionosphere scaled by (f1/f2)^2, the satellites'' P1 / P2 biases,
              the L1 multipath, NLOS and slips, their own thermal noise (bcead.replay.second_frequency);
              for the ionosphere-free combination, table: {iono: iono_free} (source: IS-GPS-200 20.3.3.3.3)'
            type: boolean
            default: false
          signal_strength:
            description: 'how the RINEX file carries the C/N0: ''s1'' an S1 observation; ''ssi'' only
              the signal-strength digit after each code and phase, as many station files (the table''s
              C/N0 is then unknown unless table.cn0_from_ssi)'
            type: string
            enum:
            - s1
            - ssi
            default: s1
        default: {}
      table:
        description: How the observation table is built from an observation file and its ephemerides.
        type: object
        additionalProperties: false
        properties:
          elevation_mask_deg:
            description: 'elevation mask; None = the format''s (RINEX 10, smartLoc 0) [deg] (source: [BCE]
              examples/rnx_2_gtsam.cpp (10 deg))'
            type:
            - number
            - 'null'
            minimum: -90.0
            maximum: 90.0
            default: null
          systems:
            description: 'RINEX: constellation letters kept (broadcast navigation is GPS only)'
            type: array
            items:
              type: string
            default:
            - G
          arcs:
            description: Carrier-phase arc detection (the authors' GPSTk DiscontinuityCorrector settings).
            type: object
            additionalProperties: false
            properties:
              threshold_sigma:
                description: 'jump test threshold k (GPSTk''s default is 4.5) (source: [DATA] bash/make_ds_1.sh
                  --break_thresh)'
                type: number
                minimum: 0.0
                default: 5.5
              window:
                description: 'most samples of the running statistics (source: [DATA] bash/make_ds_1.sh
                  --break_window)'
                type: integer
                minimum: 1
                default: 1500
              max_gap_s:
                description: 'largest gap inside an arc; None = 1.1 x the observation interval (0.11 s
                  at 10 Hz, the authors'' value) [s] (source: [BCE] examples/rnx_2_gtsam.cpp)'
                type:
                - number
                - 'null'
                minimum: 0.0
                default: null
              init_sigma_m:
                description: standard deviation of the bias assumed after a reset [m]
                type: number
                minimum: 0.0
                default: 4.0
              unstable_period_s:
                description: 'delete this long after a slip of a satellite already seen (authors: 31 s)
                  [s] (source: [BCE] examples/rnx_2_gtsam.cpp)'
                type: number
                minimum: 0.0
                default: 0.0
            default: {}
          apriori:
            description: 'RINEX a-priori receiver position: ''spp'' per-epoch single point positioning,
              ''header'' the APPROX POSITION XYZ, ''nominal'' the dataset''s fixed point; None = ''nominal''
              when the dataset gives the table a nominal point, else ''spp'''
            type:
            - string
            - 'null'
            enum:
            - spp
            - header
            - nominal
            - null
            default: null
          iono:
            description: 'RINEX ionosphere: ''klobuchar'' (L1 with the broadcast model), ''iono_free''
              (the GPS L1 / L2 ionosphere-free combination of code and phase: files with a second frequency,
              P2 / C2 or RINEX 3 C2W / C2L; noise x 2.98; bcead.model.combination) or ''none'' (source:
              [BCE] examples/rnx_2_gtsam.cpp; IS-GPS-200 20.3.3.3.3.3; RTKLIB pntpos)'
            type: string
            enum:
            - klobuchar
            - iono_free
            - none
            default: klobuchar
          tropo_mapping:
            description: 'RINEX: Saastamoinen with RTKLIB''s secant mapping, with Niell''s, or no troposphere'
            type: string
            enum:
            - secant
            - niell
            - none
            default: secant
          pseudorange_bounds_m:
            description: 'RINEX: plausible code values [m] (source: GPSTk SimpleFilter)'
            type: array
            items:
              type: number
            minItems: 2
            maxItems: 2
            default:
            - 15000000.0
            - 30000000.0
          min_satellites:
            description: 'RINEX: epochs with fewer satellites after the mask are dropped (authors: more
              than 3) (source: [BCE] examples/rnx_2_gtsam.cpp)'
            type: integer
            minimum: 1
            default: 4
          cn0_from_ssi:
            description: 'RINEX without an S (C/N0) observation of a signal: take the signal-strength
              digit''s midpoint 6 SSI + 3 as its C/N0, so that noise.weighting ''cn0'' and BCE-AD''s snr
              feature use it; false (the default) leaves it unknown (NaN): the digit is coarse, often
              9 (>= 54 dB-Hz) on every record. Counted in the table''s attrs either way (source: RINEX
              2.11 / 3.04 signal-strength table)'
            type: boolean
            default: false
          spp:
            description: 'Single point positioning: weighting, iteration and validation (RTKLIB pntpos
              defaults).'
            type: object
            additionalProperties: false
            properties:
              code_sigma_a_m:
                description: 'code variance a^2 + b^2 / sin(el): a [m] (source: RTKLIB err = 100 x 0.003)'
                type: number
                minimum: 0.0
                default: 0.3
              code_sigma_b_m:
                description: 'code variance a^2 + b^2 / sin(el): b [m] (source: RTKLIB err = 100 x 0.003)'
                type: number
                minimum: 0.0
                default: 0.3
              code_bias_sigma_m:
                description: 'code-bias model error added to the variance [m] (source: RTKLIB)'
                type: number
                minimum: 0.0
                default: 0.3
              ephemeris_sigma_m:
                description: 'ephemeris error added to the variance (URA of the 2-m broadcast accuracy
                  class) [m] (source: RTKLIB)'
                type: number
                minimum: 0.0
                default: 2.4
              iono_error_factor:
                description: 'Klobuchar model error: (this x I)^2 added (source: RTKLIB)'
                type: number
                minimum: 0.0
                default: 0.5
              tropo_sigma_m:
                description: 'Saastamoinen model error: (this / (sin el + 0.1))^2 added [m] (source: RTKLIB)'
                type: number
                minimum: 0.0
                default: 0.3
              elevation_mask_deg:
                description: mask once the position is known (table building uses the table's mask instead)
                  [deg]
                type: number
                minimum: -90.0
                maximum: 90.0
                default: 10.0
              max_iterations:
                description: 'Gauss-Newton steps per epoch (source: RTKLIB)'
                type: integer
                minimum: 1
                default: 10
              tolerance_m:
                description: 'stop an epoch when its step is below this [m] (source: RTKLIB)'
                type: number
                minimum: 0.0
                default: 0.0001
              chi2_alpha:
                description: 'reject a solution by a chi-square test of its weighted residuals at this
                  level; None = no test (source: RTKLIB)'
                type:
                - number
                - 'null'
                minimum: 0.0
                maximum: 1.0
                default: 0.001
              max_gdop:
                description: 'reject a solution above this GDOP (source: RTKLIB)'
                type: number
                minimum: 0.0
                default: 30.0
              outlier_sigma:
                description: remove the worst residual above this many sigma and re-solve; None = no screening
                type:
                - number
                - 'null'
                minimum: 0.0
                default: null
              max_outliers:
                description: most residuals removed per epoch by the screening
                type: integer
                minimum: 0
                default: 3
            default: {}
          odometry:
            description: 'libRSF files (smartLoc, Chemnitz City): keep the recording''s odom3 odometry
              with the table, in the same Parquet file (bcead.odometry; what motion.model odometry integrates)'
            type: boolean
            default: true
          window_s:
            description: keep the epochs in [start, end) seconds after the first epoch of the observation
              file (e.g. [0, 72.05] the first half of the embedded part 1); null = every epoch [s]
            type:
            - array
            - 'null'
            items:
              type: number
              minimum: 0.0
            minItems: 2
            maxItems: 2
            default: null
        default: {}
      estimators:
        description: 'runs on it: names and groups (paper, extended) of bcead.estimators, and ESTIMATOR@VARIANT
          or GROUP@VARIANT for an estimator under a variant (bcead.variants); in table order, each variant
          after its estimator; null = the top-level list'
        type:
        - array
        - 'null'
        items:
          type: string
        default: null
      settings:
        description: 'estimation settings merged over the top-level ones (bcead.settings keys, e.g. {preset:
          authors})'
        type: object
        default: {}
      variants:
        description: 'named settings overlays its runs ESTIMATOR@VARIANT use, merged over the top-level
          variants: {name: {settings: {...}, description: ...}}; the resolved spec keeps the ones it runs'
        type: object
        default: {}
        propertyNames:
          pattern: ^[a-z][a-z0-9_]*$
        additionalProperties:
          type: object
          additionalProperties: false
          required:
          - settings
          properties:
            settings:
              type: object
              description: estimation settings (bcead.settings keys) merged over the dataset's for this
                run; checked by the library
            description:
              type: string
              default: ''
              description: what the variant changes and why
      peers:
        description: 'results other tools reported on the same recording, shown beside bcead''s in the
          target''s summary: a list of {name, median, rmse, max, variance, p95, source} (statistics in
          m, variance m^2; any subset)'
        type: array
        items:
          type: object
          additionalProperties: false
          required:
          - name
          properties:
            name:
              type: string
              minLength: 1
              description: the peer (tool, method, version)
            source:
              type: string
              default: ''
              description: how the figures were measured
            median:
              type:
              - number
              - 'null'
              minimum: 0
              default: null
              description: the peer's median (m); null = not reported
            variance:
              type:
              - number
              - 'null'
              minimum: 0
              default: null
              description: the peer's variance (m^2); null = not reported
            max:
              type:
              - number
              - 'null'
              minimum: 0
              default: null
              description: the peer's max (m); null = not reported
            rmse:
              type:
              - number
              - 'null'
              minimum: 0
              default: null
              description: the peer's rmse (m); null = not reported
            p95:
              type:
              - number
              - 'null'
              minimum: 0
              default: null
              description: the peer's p95 (m); null = not reported
        default: []
  # END dataset
