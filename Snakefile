# bcead: from the public WVU data to the paper's tables and figures.
# Table of contents: config (bcead.plan) -> fetch -> dataset spec -> simulate (replay/demo) ->
# ingest -> estimate -> evaluate -> report. Targets: all (default), replay, demo, any other name
# under config targets, and each dataset name. See config/README.md.

from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/inputs.smk"
include: "workflow/rules/patterns.smk"
include: "workflow/rules/checks.smk"
include: "workflow/rules/fetch.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/ingest.smk"
include: "workflow/rules/estimate.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/report.smk"


check_config()


onstart:
    check_downloads_available()


for target_name in TARGETS:

    rule:
        name:
            target_name
        default_target: target_name == "all"
        input:
            PLAN.target_outputs(target_name),


for dataset_name in DATASETS:

    rule:
        name:
            dataset_name
        input:
            PLAN.dataset_outputs(dataset_name),
