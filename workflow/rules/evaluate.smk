# Horizontal errors of each run against the RTK reference (bcead evaluate), and the
# moving-block bootstrap of every run of a dataset together (bcead report bootstrap).


rule evaluate:
    input:
        trajectory="resources/estimates/{dataset}/{estimator}.csv",
        reference=reference_file,
    output:
        errors="resources/evaluation/{dataset}/{estimator}.errors.parquet",
        summary="resources/evaluation/{dataset}/{estimator}.summary.json",
    log:
        "logs/evaluate/{dataset}/{estimator}.log",
    benchmark:
        "benchmarks/evaluate/{dataset}/{estimator}.tsv"
    wildcard_constraints:
        estimator=ESTIMATOR_NAMES,
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        reference=reference_options,
        tolerance=config["evaluation"]["tolerance_s"],
    message:
        "Evaluate {wildcards.estimator} on {wildcards.dataset} against the reference"
    shell:
        "bcead evaluate {input.trajectory} {params.reference} --tolerance {params.tolerance}"
        " --out {output.errors} --summary {output.summary} > {log} 2>&1"


rule bootstrap:
    input:
        runs("errors"),
    output:
        ci="resources/evaluation/{dataset}/bootstrap_ci.csv",
        diff="resources/evaluation/{dataset}/bootstrap_diff.csv",
        meta="resources/evaluation/{dataset}/bootstrap.json",
    log:
        "logs/bootstrap/{dataset}.log",
    benchmark:
        "benchmarks/bootstrap/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        runs=lambda wildcards: pairs(PLAN.run_files(wildcards.dataset, "errors")),
        stem=lambda wildcards, output: output.meta.removesuffix(".json"),
        options=bootstrap_options(),
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Bootstrap intervals of {wildcards.dataset}"
    shell:
        "bcead report bootstrap --errors {params.runs} --dataset {wildcards.dataset}"
        " --out-stem {params.stem} {params.options}"
        " --csv-decimals {params.csv_decimals} > {log} 2>&1"
