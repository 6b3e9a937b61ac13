# Horizontal errors of each run against the RTK reference (bcead evaluate).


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
