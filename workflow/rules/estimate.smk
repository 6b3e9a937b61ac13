# One estimator on one dataset: trajectory, per-iteration diagnostics, per-measurement results.


rule estimate:
    input:
        table="resources/observations/{dataset}.parquet",
        spec=spec_file,
    output:
        trajectory="resources/estimates/{dataset}/{estimator}.csv",
        diagnostics="resources/estimates/{dataset}/{estimator}.diagnostics.json",
        measurements="resources/estimates/{dataset}/{estimator}.measurements.parquet",
        timings="resources/estimates/{dataset}/{estimator}.timings.json",
    log:
        "logs/estimate/{dataset}/{estimator}.log",
    benchmark:
        "benchmarks/estimate/{dataset}/{estimator}.tsv"
    wildcard_constraints:
        estimator=ESTIMATOR_NAMES,
    conda:
        "../envs/bcead.yaml"
    threads: compute("estimate", "threads")
    resources:
        mem_mb=compute("estimate", "mem_mb"),
        runtime=compute("estimate", "runtime"),
    message:
        "Estimate {wildcards.dataset} with {wildcards.estimator}"
    shell:
        "bcead estimate {input.table} --estimator {wildcards.estimator}"
        " --spec {input.spec} --out {output.trajectory}"
        " --diagnostics {output.diagnostics} --measurements {output.measurements}"
        " --timings {output.timings} > {log} 2>&1"
