# Public files, checksummed: data/<repository>/<path> from the present copy, the mirror or HTTPS.


localrules:
    fetch,


rule fetch:
    output:
        ensure("data/{repository}/{path}", non_empty=True),
    log:
        "logs/fetch/{repository}/{path}.log",
    benchmark:
        "benchmarks/fetch/{repository}/{path}.tsv"
    wildcard_constraints:
        repository="[A-Za-z0-9_.-]+",
        path=".+",
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        registry=config["registry"],
        timeout=config["fetch"]["timeout_s"],
        retries=config["fetch"]["retries"],
    message:
        "Fetch {wildcards.repository}/{wildcards.path} (git blob SHA-1 checked)"
    shell:
        "bcead fetch --registry {params.registry} --repository {wildcards.repository}"
        " --path {wildcards.path:q} --out {output:q}"
        " --timeout {params.timeout} --retries {params.retries} > {log:q} 2>&1"
