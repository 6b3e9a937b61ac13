# The resolved spec of each dataset (bcead.datasets) and its observation table.


rule dataset_spec:
    output:
        "resources/specs/{dataset}.yaml",
    log:
        "logs/dataset_spec/{dataset}.log",
    benchmark:
        "benchmarks/dataset_spec/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        spec=lambda wildcards: spec(wildcards).to_dict(),
    message:
        "Dataset spec of {wildcards.dataset}"
    script:
        "../scripts/write_spec.py"


rule observations:
    input:
        unpack(observation_inputs),
    output:
        "resources/observations/{dataset}.parquet",
    log:
        "logs/observations/{dataset}.log",
    benchmark:
        "benchmarks/observations/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: compute("observations", "threads")
    resources:
        mem_mb=compute("observations", "mem_mb"),
        runtime=compute("observations", "runtime"),
    message:
        "Observation table of {wildcards.dataset}"
    shell:
        "bcead observations --spec {input.spec} --out {output} > {log} 2>&1"
