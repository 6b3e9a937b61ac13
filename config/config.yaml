# bcead workflow configuration. Every key is described in config/README.md and validated against
# workflow/schemas/config.schema.yaml when the workflow is parsed.

# Local folder laid out like the upstream repositories (<mirror>/wvu-gnssdata/truth/drive_1.xyz, ...);
# null = $BCEAD_DATA_MIRROR, else download. Override on the command line: --config mirror=DIR
mirror: null
registry: config/datasets.tsv
fetch:
  timeout_s: 60
  retries: 3
  check_before_run: true
  probe_network: true

estimators: [paper, extended]
settings: {}
# named settings overlays a dataset can run an estimator under (ESTIMATOR@VARIANT in its
# estimators; bcead.variants): own run files, own column, compared with the plain estimator
variants:
  elevation:
    settings: {noise: {weighting: inverse_sin}}
    description: the authors' 1/sin(e) elevation weighting instead of the dataset's C/N0 weighting
  wls_start:
    settings: {start: wls}
    description: the robust iterations start from the per-epoch WLS positions instead of the l2 solution
  cn0_mask_35:
    settings: {model: {min_cn0_dbhz: 35.0}}
    description: drop the pseudoranges below 35 dB-Hz (a receiver's or an urban study's C/N0 mask)
  librsf:
    settings: {self_tuning: {variant: librsf}}
    description: libRSF's own self-tuning mixture (fixed K re-initialised each tuning, errors in metres, removeOffsetLegacy's line of sight, the mixture evaluated at every linearisation) instead of bcead's variant after Pfeifer and Protzel
  mcfs_residuals:
    settings: {bce_ad: {mcfs: {graph: residuals}}}
    description: BCE-AD's MCFS graph from the residual features alone (the metadata scored by how well they explain the residuals' structure, not by how they split the satellite tracks)
  mcfs_residuals_rules:
    settings: {bce_ad: {mcfs: {graph: residuals, n_clusters_rule: eigengap, selection: controls}}}
    description: the residual graph with the documented choice rules (K by the log eigengap, a feature kept only if it passes the threshold and beats the best control column)
evaluation:
  tolerance_s: 0.01
  # intervals of every summary figure: moving-block bootstrap, block length by the
  # Politis-White rule (block: null), fixed seed (bcead.evaluate.bootstrap)
  bootstrap: {resamples: 2000, level: 0.95, seed: 0, block: null}
report:
  decimals: 2
  csv_decimals: 3
  dpi: 150
  trace_estimators: true
  max_scatter_points: 10000
  detail_estimators: [l2, bce-ad]   # the error-over-time and residual figures
compute:
  light: {threads: 1, mem_mb: 2000, runtime: 30}
  simulate: {threads: 1, mem_mb: 4000, runtime: 30}
  observations: {threads: 1, mem_mb: 4000, runtime: 30}
  estimate: {threads: 1, mem_mb: 6000, runtime: 60}

targets:
  # the paper's three collects from the public release: the authors' _w_ss files in the paper
  # model (the reproduction) and the RINEX lq files in the standard model (the extension)
  all: [drive_1_lq_paper, drive_2_lq_paper, drive_3_lq_paper,
        drive_1_lq_standard, drive_2_lq_standard, drive_3_lq_standard]
  # the three drives replayed over their real geometry (bcead simulate), lq and hq, each read
  # twice: the replayed _w_ss file in the paper model, the replayed RINEX in the standard model
  replay: [
    replay_drive_1_lq_paper, replay_drive_1_lq_standard,
    replay_drive_1_hq_paper, replay_drive_1_hq_standard,
    replay_drive_2_lq_paper, replay_drive_2_lq_standard,
    replay_drive_2_hq_paper, replay_drive_2_hq_standard,
    replay_drive_3_lq_paper, replay_drive_3_lq_standard,
    replay_drive_3_hq_paper, replay_drive_3_hq_standard]
  # the embedded scenario (no file at all), through both model paths
  demo: [demo_paper, demo_standard]
  # REAL urban data embedded in the package (no download): the first half (142 s) of the smartLoc
  # drive through Berlin Potsdamer Platz, receiver and RTKLIB preprocessings, each with the
  # authors' random walk, a constant-velocity motion model and the car's odometry
  # (GNSS + odometry, docs/odometry.md); CC BY-SA 4.0
  real: [smartloc_berlin_pp_part1, smartloc_berlin_pp_part1_cv, smartloc_berlin_pp_part1_odo,
    smartloc_rtk_berlin_pp_part1, smartloc_rtk_berlin_pp_part1_cv, smartloc_rtk_berlin_pp_part1_odo]
  # the urban datasets of the libRSF release (GPS + GLONASS (+ Galileo, BeiDou, QZSS, SBAS)
  # pseudoranges, deep urban canyons, no carrier phase; standard model, both motion models and,
  # where the recording has odom3 odometry (smartLoc, Chemnitz City), GNSS + odometry; need the
  # network or a mirror): smartLoc (receiver preprocessing), smartLoc-RTKLIB, Chemnitz City,
  # UrbanNav (CC BY-NC-SA 4.0: non-commercial; an IMU, no odometry)
  smartloc: [smartloc_berlin_potsdamer_platz, smartloc_berlin_potsdamer_platz_cv,
    smartloc_berlin_potsdamer_platz_odo, smartloc_berlin_gendarmenmarkt,
    smartloc_berlin_gendarmenmarkt_cv, smartloc_berlin_gendarmenmarkt_odo,
    smartloc_frankfurt_main_tower, smartloc_frankfurt_main_tower_cv,
    smartloc_frankfurt_main_tower_odo, smartloc_frankfurt_westend_tower,
    smartloc_frankfurt_westend_tower_cv, smartloc_frankfurt_westend_tower_odo]
  smartloc_rtk: [smartloc_rtk_berlin_potsdamer_platz, smartloc_rtk_berlin_potsdamer_platz_cv,
    smartloc_rtk_berlin_potsdamer_platz_odo, smartloc_rtk_berlin_gendarmenmarkt,
    smartloc_rtk_berlin_gendarmenmarkt_cv, smartloc_rtk_berlin_gendarmenmarkt_odo,
    smartloc_rtk_frankfurt_main_tower, smartloc_rtk_frankfurt_main_tower_cv,
    smartloc_rtk_frankfurt_main_tower_odo, smartloc_rtk_frankfurt_westend_tower,
    smartloc_rtk_frankfurt_westend_tower_cv, smartloc_rtk_frankfurt_westend_tower_odo]
  chemnitz: [chemnitz_city, chemnitz_city_cv, chemnitz_city_odo]
  urbannav: [urbannav_hk_deep_urban, urbannav_hk_deep_urban_cv, urbannav_hk_harsh_urban,
    urbannav_hk_harsh_urban_cv, urbannav_hk_medium_urban, urbannav_hk_medium_urban_cv,
    urbannav_tk_obaida, urbannav_tk_obaida_cv, urbannav_tk_shinjuku, urbannav_tk_shinjuku_cv]
  urban: [smartloc_berlin_potsdamer_platz, smartloc_berlin_potsdamer_platz_cv,
    smartloc_berlin_potsdamer_platz_odo, smartloc_berlin_gendarmenmarkt,
    smartloc_berlin_gendarmenmarkt_cv, smartloc_berlin_gendarmenmarkt_odo,
    smartloc_frankfurt_main_tower, smartloc_frankfurt_main_tower_cv,
    smartloc_frankfurt_main_tower_odo, smartloc_frankfurt_westend_tower,
    smartloc_frankfurt_westend_tower_cv, smartloc_frankfurt_westend_tower_odo,
    smartloc_rtk_berlin_potsdamer_platz, smartloc_rtk_berlin_potsdamer_platz_cv,
    smartloc_rtk_berlin_potsdamer_platz_odo, smartloc_rtk_berlin_gendarmenmarkt,
    smartloc_rtk_berlin_gendarmenmarkt_cv, smartloc_rtk_berlin_gendarmenmarkt_odo,
    smartloc_rtk_frankfurt_main_tower, smartloc_rtk_frankfurt_main_tower_cv,
    smartloc_rtk_frankfurt_main_tower_odo, smartloc_rtk_frankfurt_westend_tower,
    smartloc_rtk_frankfurt_westend_tower_cv, smartloc_rtk_frankfurt_westend_tower_odo,
    chemnitz_city, chemnitz_city_cv, chemnitz_city_odo, urbannav_hk_deep_urban,
    urbannav_hk_deep_urban_cv, urbannav_hk_harsh_urban, urbannav_hk_harsh_urban_cv,
    urbannav_hk_medium_urban, urbannav_hk_medium_urban_cv, urbannav_tk_obaida,
    urbannav_tk_obaida_cv, urbannav_tk_shinjuku, urbannav_tk_shinjuku_cv]

# dev/test protocols (bcead.protocols): each is a target of its name; it chooses the candidate with
# the lowest criterion on each split's dev dataset and reports it on the test dataset, beside the
# hindsight best and the test's best set (results/<name>.{csv,md,tex}); no download needed
protocols:
  protocol:
    description: >
      choose on one half of part 1, report on the other, both directions and both
      preprocessings: does a ranking on one stretch of a drive predict the next?
    criterion: median
    # the batch estimators at their default settings, the authors' elevation weighting as a
    # noise-model variant of the two kernels with the lowest medians on part 1, and the WLS
    # start of the three re-descending M-estimators (the start decides their minimum)
    candidates: [paper, huber, cauchy, geman-mcclure, tukey, welsch, gnc-gm, gnc-tls, stmm,
      stsm, dcs@elevation, tukey@elevation, geman-mcclure@wls_start, tukey@wls_start,
      welsch@wls_start]
    splits:
      - {dev: smartloc_berlin_pp_part1_first, test: smartloc_berlin_pp_part1_second}
      - {dev: smartloc_berlin_pp_part1_second, test: smartloc_berlin_pp_part1_first}
      - {dev: smartloc_rtk_berlin_pp_part1_first, test: smartloc_rtk_berlin_pp_part1_second}
      - {dev: smartloc_rtk_berlin_pp_part1_second, test: smartloc_rtk_berlin_pp_part1_first}

datasets:
  drive_1_lq_paper:
    kind: wvu-gtsam
    title: "WVU collect 1 (lq, authors' _w_ss file, paper model)"
    files:
      obs: {repository: wvu-gnssdata, path: gtsam/drive_1_lq_w_ss.gtsam}
      reference: {repository: wvu-gnssdata, path: truth/drive_1.xyz}
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
    estimators: [paper]  # the paper's five, in the paper's order
  drive_2_lq_paper:
    kind: wvu-gtsam
    title: "WVU collect 2 (lq, authors' _w_ss file, paper model)"
    files:
      obs: {repository: wvu-gnssdata, path: gtsam/drive_2_lq_w_ss.gtsam}
      reference: {repository: wvu-gnssdata, path: truth/drive_2.xyz}
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
    estimators: [paper]  # the paper's five, in the paper's order
  drive_3_lq_paper:
    kind: wvu-gtsam
    title: "WVU collect 3 (lq, authors' _w_ss file, paper model)"
    files:
      obs: {repository: wvu-gnssdata, path: gtsam/drive_3_lq_w_ss.gtsam}
      reference: {repository: wvu-gnssdata, path: truth/drive_3.xyz}
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
    estimators: [paper]  # the paper's five, in the paper's order
  drive_1_lq_standard:
    kind: wvu-rinex
    title: "WVU collect 1 (lq, RINEX, standard model)"
    files:
      obs: {repository: wvu-gnssdata, path: rinex/drive_1_lq.19O}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
      reference: {repository: wvu-gnssdata, path: truth/drive_1.xyz}
    mode: standard
    estimators: [paper]  # the paper's five, in the paper's order
  drive_2_lq_standard:
    kind: wvu-rinex
    title: "WVU collect 2 (lq, RINEX, standard model)"
    files:
      obs: {repository: wvu-gnssdata, path: rinex/drive_2_lq.19O}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
      reference: {repository: wvu-gnssdata, path: truth/drive_2.xyz}
    mode: standard
    estimators: [paper]  # the paper's five, in the paper's order
  drive_3_lq_standard:
    kind: wvu-rinex
    title: "WVU collect 3 (lq, RINEX, standard model)"
    files:
      obs: {repository: wvu-gnssdata, path: rinex/drive_3_lq.19O}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
      reference: {repository: wvu-gnssdata, path: truth/drive_3.xyz}
    mode: standard
    estimators: [paper]  # the paper's five, in the paper's order
  replay_drive_1_lq_paper:
    kind: replay
    title: "Replay: WVU drive 1 (lq, replayed _w_ss file, paper model)"
    simulation: drive_1_lq
    variant: lq
    seed: 10
    files: &drive_1_lq
      reference: {repository: wvu-gnssdata, path: truth/drive_1.xyz}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
    observations: gtsam
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  replay_drive_1_lq_standard:
    kind: replay
    title: "Replay: WVU drive 1 (lq, replayed RINEX, standard model)"
    simulation: drive_1_lq
    variant: lq
    seed: 10
    files: *drive_1_lq
    observations: rinex
    mode: standard
  replay_drive_1_hq_paper:
    kind: replay
    title: "Replay: WVU drive 1 (hq, replayed _w_ss file, paper model)"
    simulation: drive_1_hq
    variant: hq
    seed: 11
    files: &drive_1_hq
      reference: {repository: wvu-gnssdata, path: truth/drive_1.xyz}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
    observations: gtsam
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  replay_drive_1_hq_standard:
    kind: replay
    title: "Replay: WVU drive 1 (hq, replayed RINEX, standard model)"
    simulation: drive_1_hq
    variant: hq
    seed: 11
    files: *drive_1_hq
    observations: rinex
    mode: standard
  replay_drive_2_lq_paper:
    kind: replay
    title: "Replay: WVU drive 2 (lq, replayed _w_ss file, paper model)"
    simulation: drive_2_lq
    variant: lq
    seed: 20
    files: &drive_2_lq
      reference: {repository: wvu-gnssdata, path: truth/drive_2.xyz}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
    observations: gtsam
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  replay_drive_2_lq_standard:
    kind: replay
    title: "Replay: WVU drive 2 (lq, replayed RINEX, standard model)"
    simulation: drive_2_lq
    variant: lq
    seed: 20
    files: *drive_2_lq
    observations: rinex
    mode: standard
  replay_drive_2_hq_paper:
    kind: replay
    title: "Replay: WVU drive 2 (hq, replayed _w_ss file, paper model)"
    simulation: drive_2_hq
    variant: hq
    seed: 21
    files: &drive_2_hq
      reference: {repository: wvu-gnssdata, path: truth/drive_2.xyz}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
    observations: gtsam
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  replay_drive_2_hq_standard:
    kind: replay
    title: "Replay: WVU drive 2 (hq, replayed RINEX, standard model)"
    simulation: drive_2_hq
    variant: hq
    seed: 21
    files: *drive_2_hq
    observations: rinex
    mode: standard
  replay_drive_3_lq_paper:
    kind: replay
    title: "Replay: WVU drive 3 (lq, replayed _w_ss file, paper model)"
    simulation: drive_3_lq
    variant: lq
    seed: 30
    files: &drive_3_lq
      reference: {repository: wvu-gnssdata, path: truth/drive_3.xyz}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
    observations: gtsam
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  replay_drive_3_lq_standard:
    kind: replay
    title: "Replay: WVU drive 3 (lq, replayed RINEX, standard model)"
    simulation: drive_3_lq
    variant: lq
    seed: 30
    files: *drive_3_lq
    observations: rinex
    mode: standard
  replay_drive_3_hq_paper:
    kind: replay
    title: "Replay: WVU drive 3 (hq, replayed _w_ss file, paper model)"
    simulation: drive_3_hq
    variant: hq
    seed: 31
    files: &drive_3_hq
      reference: {repository: wvu-gnssdata, path: truth/drive_3.xyz}
      nav: {repository: wvu-gnssdata, path: shared_data/brdc.18n}
      sp3: {repository: wvu-gnssdata, path: shared_data/rapid.sp3}
      dcb:
        - {repository: wvu-gnssdata, path: shared_data/p1c1_12.DCB}
        - {repository: wvu-gnssdata, path: shared_data/p1p2_12.DCB}
    observations: gtsam
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  replay_drive_3_hq_standard:
    kind: replay
    title: "Replay: WVU drive 3 (hq, replayed RINEX, standard model)"
    simulation: drive_3_hq
    variant: hq
    seed: 31
    files: *drive_3_hq
    observations: rinex
    mode: standard
  smartloc_berlin_potsdamer_platz:
    kind: smartloc
    title: "smartLoc Berlin, Potsdamer Platz (receiver preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_berlin_potsdamer_platz_cv:
    kind: smartloc
    title: "smartLoc Berlin, Potsdamer Platz (receiver preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_berlin_potsdamer_platz_odo:
    kind: smartloc
    title: "smartLoc Berlin, Potsdamer Platz (receiver preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  smartloc_berlin_gendarmenmarkt:
    kind: smartloc
    title: "smartLoc Berlin, Gendarmenmarkt (receiver preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_berlin_gendarmenmarkt_cv:
    kind: smartloc
    title: "smartLoc Berlin, Gendarmenmarkt (receiver preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_berlin_gendarmenmarkt_odo:
    kind: smartloc
    title: "smartLoc Berlin, Gendarmenmarkt (receiver preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  smartloc_frankfurt_main_tower:
    kind: smartloc
    title: "smartLoc Frankfurt, Main Tower (receiver preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_frankfurt_main_tower_cv:
    kind: smartloc
    title: "smartLoc Frankfurt, Main Tower (receiver preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_frankfurt_main_tower_odo:
    kind: smartloc
    title: "smartLoc Frankfurt, Main Tower (receiver preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  smartloc_frankfurt_westend_tower:
    kind: smartloc
    title: "smartLoc Frankfurt, Westend Tower (receiver preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_frankfurt_westend_tower_cv:
    kind: smartloc
    title: "smartLoc Frankfurt, Westend Tower (receiver preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_frankfurt_westend_tower_odo:
    kind: smartloc
    title: "smartLoc Frankfurt, Westend Tower (receiver preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  smartloc_rtk_berlin_potsdamer_platz:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Berlin, Potsdamer Platz (RTKLIB preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Potsdamer_Platz_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Potsdamer_Platz_RTK_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_rtk_berlin_potsdamer_platz_cv:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Berlin, Potsdamer Platz (RTKLIB preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Potsdamer_Platz_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Potsdamer_Platz_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_rtk_berlin_potsdamer_platz_odo:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Berlin, Potsdamer Platz (RTKLIB preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Potsdamer_Platz_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Potsdamer_Platz_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  smartloc_rtk_berlin_gendarmenmarkt:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Berlin, Gendarmenmarkt (RTKLIB preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Gendarmenmarkt_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Gendarmenmarkt_RTK_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_rtk_berlin_gendarmenmarkt_cv:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Berlin, Gendarmenmarkt (RTKLIB preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Gendarmenmarkt_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Gendarmenmarkt_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_rtk_berlin_gendarmenmarkt_odo:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Berlin, Gendarmenmarkt (RTKLIB preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Gendarmenmarkt_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Berlin_Gendarmenmarkt_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  smartloc_rtk_frankfurt_main_tower:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Frankfurt, Main Tower (RTKLIB preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Main_Tower_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Main_Tower_RTK_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_rtk_frankfurt_main_tower_cv:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Frankfurt, Main Tower (RTKLIB preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Main_Tower_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Main_Tower_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_rtk_frankfurt_main_tower_odo:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Frankfurt, Main Tower (RTKLIB preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Main_Tower_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Main_Tower_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  smartloc_rtk_frankfurt_westend_tower:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Frankfurt, Westend Tower (RTKLIB preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Westend_Tower_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Westend_Tower_RTK_GT.txt}
    settings: {noise: {weighting: cn0}}
  smartloc_rtk_frankfurt_westend_tower_cv:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Frankfurt, Westend Tower (RTKLIB preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Westend_Tower_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Westend_Tower_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_rtk_frankfurt_westend_tower_odo:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Frankfurt, Westend Tower (RTKLIB preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Westend_Tower_RTK_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc-RTKLIB/Frankfurt_Westend_Tower_RTK_GT.txt}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
  chemnitz_city:
    kind: chemnitz
    title: "Chemnitz City (GPS only, no C/N0: elevation weighting, random walk)"
    files:
      obs: {repository: librsf, path: "datasets/Chemnitz City/Chemnitz_Input.txt"}
      reference: {repository: librsf, path: "datasets/Chemnitz City/Chemnitz_GT.txt"}
  chemnitz_city_cv:
    kind: chemnitz
    title: "Chemnitz City (GPS only, no C/N0: elevation weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: "datasets/Chemnitz City/Chemnitz_Input.txt"}
      reference: {repository: librsf, path: "datasets/Chemnitz City/Chemnitz_GT.txt"}
    settings: {motion: {model: constant_velocity}}
  chemnitz_city_odo:
    kind: chemnitz
    title: "Chemnitz City (GPS only, no C/N0: elevation weighting, GNSS + odometry)"
    files:
      obs: {repository: librsf, path: "datasets/Chemnitz City/Chemnitz_Input.txt"}
      reference: {repository: librsf, path: "datasets/Chemnitz City/Chemnitz_GT.txt"}
    settings: {motion: {model: odometry}, solver: {factorization: auto}}
  urbannav_hk_deep_urban:
    kind: urbannav
    title: "UrbanNav Hong Kong, deep urban (C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Deep_Urban.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Deep_Urban.zip}
    settings: {noise: {weighting: cn0}}
  urbannav_hk_deep_urban_cv:
    kind: urbannav
    title: "UrbanNav Hong Kong, deep urban (C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Deep_Urban.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Deep_Urban.zip}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  urbannav_hk_harsh_urban:
    kind: urbannav
    title: "UrbanNav Hong Kong, harsh urban (C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Harsh_Urban_.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Harsh_Urban_.zip}
    settings: {noise: {weighting: cn0}}
  urbannav_hk_harsh_urban_cv:
    kind: urbannav
    title: "UrbanNav Hong Kong, harsh urban (C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Harsh_Urban_.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Harsh_Urban_.zip}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  urbannav_hk_medium_urban:
    kind: urbannav
    title: "UrbanNav Hong Kong, medium urban (C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Medium_Urban.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Medium_Urban.zip}
    settings: {noise: {weighting: cn0}}
  urbannav_hk_medium_urban_cv:
    kind: urbannav
    title: "UrbanNav Hong Kong, medium urban (C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Medium_Urban.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_HK_Medium_Urban.zip}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  urbannav_tk_obaida:
    kind: urbannav
    title: "UrbanNav Tokyo, Odaiba (C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Obaida.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Obaida.zip}
    settings: {noise: {weighting: cn0}}
  urbannav_tk_obaida_cv:
    kind: urbannav
    title: "UrbanNav Tokyo, Odaiba (C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Obaida.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Obaida.zip}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  urbannav_tk_shinjuku:
    kind: urbannav
    title: "UrbanNav Tokyo, Shinjuku (C/N0 weighting, random walk)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Shinjuku.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Shinjuku.zip}
    settings: {noise: {weighting: cn0}}
  urbannav_tk_shinjuku_cv:
    kind: urbannav
    title: "UrbanNav Tokyo, Shinjuku (C/N0 weighting, constant velocity)"
    files:
      obs: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Shinjuku.zip}
      reference: {repository: librsf, path: datasets/UrbanNav/UrbanNav_TK_Shinjuku.zip}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
  smartloc_berlin_pp_part1:
    kind: smartloc
    group: real
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1 (receiver preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz}
    settings: {noise: {weighting: cn0}}
    estimators: [paper, extended, l2@elevation, dcs@elevation, bce-ad@elevation,
      l2@cn0_mask_35, dcs@cn0_mask_35, bce-ad@cn0_mask_35,
      dcs@wls_start, geman-mcclure@wls_start, tukey@wls_start,
      welsch@wls_start, gnc-gm@wls_start, gnc-tls@wls_start, bce-ad@mcfs_residuals, bce-ad@mcfs_residuals_rules,
      stmm@librsf, stsm@librsf]
    peers: &peers_pp1_receiver
      - {name: libRSF stmm, median: 15.71, rmse: 18.92, max: 53.7, source: "libRSF (d54801a) IV19 self-tuning max-mixture, GNSS only"}
      - {name: libRSF App_GNSS, median: 17.72, rmse: 24.64, max: 70.1, source: "libRSF App_GNSS, its default configuration minus odometry"}
      - {name: libRSF Gaussian, median: 25.39, rmse: 32.00, max: 78.9, source: "libRSF, Gaussian pseudorange factors"}
      - {name: gnss_lib_py WLS, median: 23.15, rmse: 31.24, max: 79.1, source: "gnss_lib_py 1.1 weighted least squares, per epoch"}
      - {name: gtsam DCS, median: 15.25, rmse: 25.42, max: 62.7, source: "gtsam 4.3 PseudorangeFactor + DCS + random walk"}
  smartloc_berlin_pp_part1_cv:
    kind: smartloc
    group: real
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1 (receiver preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
    estimators: [paper, extended, dcs@wls_start, geman-mcclure@wls_start, tukey@wls_start,
      welsch@wls_start, gnc-gm@wls_start, gnc-tls@wls_start, bce-ad@mcfs_residuals, bce-ad@mcfs_residuals_rules]
    peers: *peers_pp1_receiver
  smartloc_rtk_berlin_pp_part1:
    kind: smartloc-rtk
    group: real
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1 (RTKLIB preprocessing, C/N0 weighting, random walk)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_GT.txt.gz}
    settings: {noise: {weighting: cn0}}
    estimators: [paper, extended, l2@elevation, dcs@elevation, bce-ad@elevation,
      l2@cn0_mask_35, dcs@cn0_mask_35, bce-ad@cn0_mask_35,
      dcs@wls_start, geman-mcclure@wls_start, tukey@wls_start,
      welsch@wls_start, gnc-gm@wls_start, gnc-tls@wls_start, bce-ad@mcfs_residuals, bce-ad@mcfs_residuals_rules,
      stmm@librsf, stsm@librsf]
    peers: &peers_pp1_rtk
      - {name: libRSF stmm, median: 19.19, rmse: 27.26, max: 64.3, source: "libRSF (d54801a) IV19 self-tuning max-mixture, GNSS only"}
      - {name: libRSF App_GNSS, median: 18.05, rmse: 25.92, max: 54.6, source: "libRSF App_GNSS, its default configuration minus odometry"}
      - {name: libRSF Gaussian, median: 23.47, rmse: 31.97, max: 83.8, source: "libRSF, Gaussian pseudorange factors"}
      - {name: gnss_lib_py WLS, median: 22.00, rmse: 31.61, max: 83.8, source: "gnss_lib_py 1.1 weighted least squares, per epoch"}
      - {name: gtsam DCS, median: 21.36, rmse: 30.38, max: 67.2, source: "gtsam 4.3 PseudorangeFactor + DCS + random walk"}
  smartloc_rtk_berlin_pp_part1_cv:
    kind: smartloc-rtk
    group: real
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1 (RTKLIB preprocessing, C/N0 weighting, constant velocity)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_GT.txt.gz}
    settings: {noise: {weighting: cn0}, motion: {model: constant_velocity}}
    estimators: [paper, extended, dcs@wls_start, geman-mcclure@wls_start, tukey@wls_start,
      welsch@wls_start, gnc-gm@wls_start, gnc-tls@wls_start, bce-ad@mcfs_residuals, bce-ad@mcfs_residuals_rules]
    peers: *peers_pp1_rtk
  smartloc_berlin_pp_part1_odo:
    kind: smartloc
    group: real
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1 (receiver preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
    estimators: [paper, extended, bce-ad@mcfs_residuals, bce-ad@mcfs_residuals_rules]
    peers: &peers_pp1_receiver_odo
      - {name: libRSF stmm EM + odometry, median: 16.03, rmse: 14.47, max: 34.7, source: "libRSF (d54801a) IV19 self-tuning max-mixture (EM), GNSS + odometry"}
      - {name: libRSF stmm VBI + odometry, median: 10.63, rmse: 11.86, max: 38.2, source: "libRSF (d54801a) IV19 self-tuning max-mixture (VBI), GNSS + odometry"}
  smartloc_rtk_berlin_pp_part1_odo:
    kind: smartloc-rtk
    group: real
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1 (RTKLIB preprocessing, C/N0 weighting, GNSS + odometry)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_GT.txt.gz}
    settings: {noise: {weighting: cn0}, motion: {model: odometry}, solver: {factorization: auto}}
    estimators: [paper, extended, bce-ad@mcfs_residuals, bce-ad@mcfs_residuals_rules]
    peers: &peers_pp1_rtk_odo
      - {name: libRSF stmm EM + odometry, median: 5.60, rmse: 8.00, max: 24.0, source: "libRSF (d54801a) IV19 self-tuning max-mixture (EM), GNSS + odometry"}
      - {name: libRSF stmm VBI + odometry, median: 5.71, rmse: 7.52, max: 30.3, source: "libRSF (d54801a) IV19 self-tuning max-mixture (VBI), GNSS + odometry"}
  # the dev/test protocol's datasets: part 1 cut into its first and second halves (343 epochs
  # each; table.window_s, seconds after the file's first epoch), both preprocessings; they run
  # the protocol's candidates only
  smartloc_berlin_pp_part1_first: &pp1_half
    kind: smartloc
    group: protocol
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1, first half (receiver preprocessing)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz}
    table: {window_s: [0.0, 72.05]}
    settings: {noise: {weighting: cn0}}
    estimators: [paper, huber, cauchy, geman-mcclure, tukey, welsch, gnc-gm, gnc-tls, stmm,
      stsm, dcs@elevation, tukey@elevation, geman-mcclure@wls_start, tukey@wls_start,
      welsch@wls_start]
  smartloc_berlin_pp_part1_second:
    <<: *pp1_half
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1, second half (receiver preprocessing)"
    table: {window_s: [72.05, 1000.0]}
  smartloc_rtk_berlin_pp_part1_first: &pp1_rtk_half
    <<: *pp1_half
    kind: smartloc-rtk
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1, first half (RTKLIB preprocessing)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_GT.txt.gz}
  smartloc_rtk_berlin_pp_part1_second:
    <<: *pp1_rtk_half
    title: "Real: smartLoc Berlin Potsdamer Platz, part 1, second half (RTKLIB preprocessing)"
    table: {window_s: [72.05, 1000.0]}
  demo_paper:
    kind: demo
    title: "Demo: embedded scenario (_w_ss layout, paper model)"
    simulation: demo
    variant: lq
    seed: 7
    observations: gtsam
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  demo_standard:
    kind: demo
    title: "Demo: embedded scenario (RINEX, standard model)"
    simulation: demo
    variant: lq
    seed: 7
    observations: rinex
    mode: standard
