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

estimators: [paper]
settings: {}
evaluation:
  tolerance_s: 0.01
report:
  decimals: 2
  csv_decimals: 3
  dpi: 150
  trace_estimators: true
  max_scatter_points: 10000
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
  # the smartLoc urban recordings of libRSF (GPS + GLONASS pseudoranges, 5 Hz, deep urban
  # canyons, no carrier phase): the standard model only
  smartloc: [smartloc_berlin_potsdamer_platz, smartloc_berlin_gendarmenmarkt,
             smartloc_frankfurt_main_tower, smartloc_frankfurt_westend_tower]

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
  drive_2_lq_paper:
    kind: wvu-gtsam
    title: "WVU collect 2 (lq, authors' _w_ss file, paper model)"
    files:
      obs: {repository: wvu-gnssdata, path: gtsam/drive_2_lq_w_ss.gtsam}
      reference: {repository: wvu-gnssdata, path: truth/drive_2.xyz}
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
  drive_3_lq_paper:
    kind: wvu-gtsam
    title: "WVU collect 3 (lq, authors' _w_ss file, paper model)"
    files:
      obs: {repository: wvu-gnssdata, path: gtsam/drive_3_lq_w_ss.gtsam}
      reference: {repository: wvu-gnssdata, path: truth/drive_3.xyz}
    nominal: [856514.1467, -4843013.0689, 4047939.8237]
    mode: paper
    settings: {preset: authors}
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
    title: "smartLoc Berlin, Potsdamer Platz (pseudoranges, standard model)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Potsdamer_Platz_GT.txt}
    reference_format: smartloc
    mode: standard
  smartloc_berlin_gendarmenmarkt:
    kind: smartloc
    title: "smartLoc Berlin, Gendarmenmarkt (pseudoranges, standard model)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Berlin_Gendarmenmarkt_GT.txt}
    reference_format: smartloc
    mode: standard
  smartloc_frankfurt_main_tower:
    kind: smartloc
    title: "smartLoc Frankfurt, Main Tower (pseudoranges, standard model)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Main_Tower_GT.txt}
    reference_format: smartloc
    mode: standard
  smartloc_frankfurt_westend_tower:
    kind: smartloc
    title: "smartLoc Frankfurt, Westend Tower (pseudoranges, standard model)"
    files:
      obs: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_Input.txt}
      reference: {repository: librsf, path: datasets/smartLoc/Frankfurt_Westend_Tower_GT.txt}
    reference_format: smartloc
    mode: standard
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
