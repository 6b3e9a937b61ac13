# Tiny test configuration, merged over config/config.yaml by the workflow tests:
#   snakemake --cores 2 demo --configfile config/config.yaml config/test/config.yaml
# Same datasets and rules; only the robust iteration limit is cut so that the end-to-end tests
# take minutes, not tens of minutes. Never used for results/.
settings:
  bce:
    max_iterations: 2
report:
  max_scatter_points: 2000
# Datasets whose files are embedded in the package (bcead.data.embedded): the first half of the
# real smartLoc Berlin Potsdamer Platz recording in both preprocessings, no download and no
# mirror (run by tests/test_workflow_user_datasets.py as the target 'embedded'; the paper's
# estimators only, to keep the test short).
datasets:
  smartloc_part1_embedded:
    kind: smartloc
    title: "smartLoc Berlin, Potsdamer Platz, part 1 (embedded files)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz}
    estimators: [paper]
  smartloc_rtk_part1_embedded:
    kind: smartloc-rtk
    title: "smartLoc-RTKLIB Berlin, Potsdamer Platz, part 1 (embedded files)"
    files:
      obs: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_Input.txt.gz}
      reference: {embedded: smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_GT.txt.gz}
    settings: {motion: {model: constant_velocity}}
    estimators: [paper]
targets:
  embedded: [smartloc_part1_embedded, smartloc_rtk_part1_embedded]
