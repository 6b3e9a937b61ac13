# Tables and figures under results/<group>/<dataset>/ (bcead report), one rule per entry of
# REPORTS, made by report_rule below; and the summary per target. Adding a table or figure is one
# entry here (its inputs, its outputs as (key prefix, stem of bcead.plan.OUTPUTS), the params
# beyond the title and the out-stems, the message and the command) and its Output in the plan
# (extensions, caption, which datasets get it).


wildcard_constraints:
    group="[a-z][a-z0-9_-]*",
    dataset="[A-Za-z][A-Za-z0-9_]*",


DPI, DECIMALS = config["report"]["dpi"], config["report"]["decimals"]
CSV_DECIMALS = config["report"]["csv_decimals"]
MAX_POINTS = config["report"]["max_scatter_points"]

REPORTS = {
    "stats_table": {
        "input": {"runs": runs("summary"), "bootstrap": bootstrap_files},
        "output": [
            ("", "stats"),
            ("extra_", "stats_extra"),
        ],
        "params": {
            "runs": run_pairs("summary"),
            "bootstrap": bootstrap_stem,
            "decimals": DECIMALS,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Statistic tables of {wildcards.dataset}",
        "shell": "bcead report stats --summary {params.runs} --title {params.title:q}"
        " --out-stem {params.stem} --extra-stem {params.extra_stem}"
        " --bootstrap {params.bootstrap:q}"
        " --decimals {params.decimals} --csv-decimals {params.csv_decimals}",
    },
    "box_plot": {
        "input": {"runs": runs("errors")},
        "output": [("", "boxplot")],
        "params": {
            "runs": run_pairs("errors"),
            "dpi": DPI,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Box plot of {wildcards.dataset}",
        "shell": "bcead report boxplot --errors {params.runs} --title {params.title:q}"
        " --out-stem {params.stem} --dpi {params.dpi}"
        " --csv-decimals {params.csv_decimals}",
    },
    "ground_trace": {
        "input": {"reference": reference_file, "errors": trace_errors},
        "output": [("", "trace")],
        "params": {
            "runs": trace_option,
            "reference": reference_options,
            "label": reference_label,
            "dpi": DPI,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Ground trace of {wildcards.dataset}",
        "shell": "bcead report trace {params.reference} --reference-label {params.label:q}"
        " {params.runs} --title {params.title:q}"
        " --out-stem {params.stem} --dpi {params.dpi} --csv-decimals {params.csv_decimals}",
    },
    "error_time": {
        "input": {
            "errors": detail_runs("errors"),
            "measurements": detail_runs("measurements"),
        },
        "output": [("", "error_time")],
        "params": {
            "errors": detail_pairs("errors"),
            "measurements": detail_pairs("measurements"),
            "dpi": DPI,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Horizontal error over time on {wildcards.dataset}",
        "shell": "bcead report error-time --errors {params.errors}"
        " --measurements {params.measurements} --title {params.title:q}"
        " --out-stem {params.stem} --dpi {params.dpi} --csv-decimals {params.csv_decimals}",
    },
    "error_cdf": {
        "input": {"runs": runs("errors")},
        "output": [("", "error_cdf")],
        "params": {
            "runs": run_pairs("errors"),
            "dpi": DPI,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "CDF of the horizontal error on {wildcards.dataset}",
        "shell": "bcead report error-cdf --errors {params.runs} --title {params.title:q}"
        " --out-stem {params.stem} --dpi {params.dpi} --csv-decimals {params.csv_decimals}",
    },
    "residuals": {
        "input": {"runs": detail_runs("measurements")},
        "output": [("", "residuals")],
        "params": {
            "runs": detail_pairs("measurements"),
            "dpi": DPI,
            "max_points": MAX_POINTS,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Residuals vs elevation and C/N0 on {wildcards.dataset}",
        "shell": "bcead report residuals --measurements {params.runs} --title {params.title:q}"
        " --out-stem {params.stem} --dpi {params.dpi} --max-points {params.max_points}"
        " --csv-decimals {params.csv_decimals}",
    },
    "feature_table": {
        "input": {
            "diagnostics": "resources/estimates/{dataset}/bce-ad.diagnostics.json"
        },
        "output": [
            ("", "features"),
            ("grid_", "features_grid"),
        ],
        "params": {"dpi": DPI},
        "message": "Features selected by BCE-AD per iteration on {wildcards.dataset}",
        "shell": "bcead report features --diagnostics {input.diagnostics}"
        " --title {params.title:q} --out-stem {params.stem}"
        " --figure-stem {params.grid_stem} --dpi {params.dpi}",
    },
    "partitions": {
        "input": {
            "bce": "resources/estimates/{dataset}/bce.measurements.parquet",
            "bce_ad": "resources/estimates/{dataset}/bce-ad.measurements.parquet",
        },
        "output": [("", "partitions")],
        "params": {"dpi": DPI, "max_points": MAX_POINTS, "csv_decimals": CSV_DECIMALS},
        "message": "Final partitions of BCE and BCE-AD on {wildcards.dataset}",
        "shell": "bcead report partitions --measurements bce={input.bce} bce-ad={input.bce_ad}"
        " --title {params.title:q} --out-stem {params.stem} --dpi {params.dpi}"
        " --max-points {params.max_points} --csv-decimals {params.csv_decimals}",
    },
    "domains": {
        "input": {
            "measurements": "resources/estimates/{dataset}/bce-ad.measurements.parquet",
            "labels": simulated_labels,
        },
        "output": [("", "domains")],
        "params": {
            "labels": labels_option,
            "dpi": DPI,
            "max_points": MAX_POINTS,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Residual vs augmented domain on {wildcards.dataset}",
        "shell": "bcead report domains --measurements {input.measurements} {params.labels}"
        " --title {params.title:q} --out-stem {params.stem} --dpi {params.dpi}"
        " --max-points {params.max_points} --csv-decimals {params.csv_decimals}",
    },
    "faults": {
        "input": {"labels": simulated_labels, "measurements": runs("measurements")},
        "output": [("", "faults")],
        "params": {
            "runs": run_pairs("measurements"),
            "decimals": DECIMALS,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Down-weighted measurements vs injected faults on {wildcards.dataset}",
        "shell": "bcead report faults --labels {input.labels} --measurements {params.runs}"
        " --title {params.title:q} --out-stem {params.stem}"
        " --decimals {params.decimals} --csv-decimals {params.csv_decimals}",
    },
    "code_errors": {
        "input": {
            "observations": "resources/observations/{dataset}.parquet",
            "reference": reference_file,
        },
        "output": [("", "code_errors")],
        "params": {
            "reference": reference_options,
            "tolerance": config["evaluation"]["tolerance_s"],
            "decimals": DECIMALS,
            "csv_decimals": CSV_DECIMALS,
        },
        "message": "Code errors at the reference on {wildcards.dataset}",
        "shell": "bcead report errors --observations {input.observations} {params.reference}"
        " --tolerance {params.tolerance} --title {params.title:q} --out-stem {params.stem}"
        " --decimals {params.decimals} --csv-decimals {params.csv_decimals}",
    },
}
"""Every per-dataset table and figure rule: name -> its entry (see the head of this file)."""


for report_name, entry in REPORTS.items():
    report_rule(report_name, entry)


rule summary:
    input:
        runs=lambda wildcards: list(PLAN.summary_runs(wildcards.stem).values()),
        specs=lambda wildcards: PLAN.summary_specs(wildcards.stem),
        bootstrap=lambda wildcards: PLAN.summary_bootstrap(wildcards.stem),
        diagnostics=lambda wildcards: list(
            PLAN.summary_diagnostics(wildcards.stem).values()
        ),
    output:
        csv=report(
            "results/{stem}.csv",
            caption="../report/summary.rst",
            category="summaries",
        ),
        md="results/{stem}.md",
        tex="results/{stem}.tex",
        ci=report(
            "results/{stem}_ci.csv",
            caption="../report/summary_ci.rst",
            category="summaries",
        ),
        diff="results/{stem}_diff.csv",
        png=report(
            "results/{stem}/intervals.png",
            caption="../report/summary_ci.rst",
            category="summaries",
        ),
        pdf="results/{stem}/intervals.pdf",
        figure_csv="results/{stem}/intervals.csv",
        minima="results/{stem}/minima.csv",
    log:
        "logs/summary/{stem}.log",
    benchmark:
        "benchmarks/summary/{stem}.tsv"
    wildcard_constraints:
        stem=SUMMARY_STEMS,
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        runs=lambda wildcards: pairs(PLAN.summary_runs(wildcards.stem)),
        specs=lambda wildcards, input: option("--specs", input.specs),
        bootstrap=lambda wildcards: option(
            "--bootstrap", PLAN.summary_bootstrap_stems(wildcards.stem)
        ),
        diagnostics=lambda wildcards: option(
            "--diagnostics", pairs(PLAN.summary_diagnostics(wildcards.stem)).split()
        ),
        dpi=config["report"]["dpi"],
        title=lambda wildcards: f"Summary of target '{wildcards.stem.removeprefix('summary_')}'",
        out_stem=lambda wildcards, output: output.csv.removesuffix(".csv"),
        decimals=config["report"]["decimals"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Summary table {wildcards.stem}"
    shell:
        "bcead report summary --summary {params.runs} --title {params.title:q}"
        " {params.specs} {params.bootstrap} --minima {params.diagnostics}"
        " --out-stem {params.out_stem}"
        " --decimals {params.decimals} --csv-decimals {params.csv_decimals}"
        " --dpi {params.dpi} > {log} 2>&1"


rule protocol_table:
    input:
        errors=lambda wildcards: list(PLAN.protocol_errors(wildcards.protocol).values()),
        specs=lambda wildcards: PLAN.protocol_specs(wildcards.protocol),
    output:
        csv=report(
            "results/{protocol}.csv",
            caption="../report/protocol.rst",
            category="summaries",
        ),
        md="results/{protocol}.md",
        tex="results/{protocol}.tex",
    log:
        "logs/protocol_table/{protocol}.log",
    benchmark:
        "benchmarks/protocol_table/{protocol}.tsv"
    wildcard_constraints:
        protocol=PROTOCOLS,
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        errors=lambda wildcards: pairs(PLAN.protocol_errors(wildcards.protocol)),
        splits=lambda wildcards: PLAN.protocol_splits(wildcards.protocol),
        criterion=lambda wildcards: PLAN.protocols[wildcards.protocol].criterion,
        title=lambda wildcards: f"Dev/test protocol '{wildcards.protocol}'",
        stem=lambda wildcards, output: output.csv.removesuffix(".csv"),
        options=bootstrap_options(),
        decimals=config["report"]["decimals"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Dev/test protocol {wildcards.protocol}"
    shell:
        "bcead report protocol --errors {params.errors} --split {params.splits}"
        " --criterion {params.criterion} --specs {input.specs} --title {params.title:q}"
        " --out-stem {params.stem} {params.options} --decimals {params.decimals}"
        " --csv-decimals {params.csv_decimals} > {log} 2>&1"
