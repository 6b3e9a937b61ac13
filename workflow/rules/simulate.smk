# Replayed drives (bcead simulate over a real drive's truth and ephemerides) and the embedded demo,
# each from the spec of the first dataset that reads the simulation.


rule simulate_replay:
    input:
        unpack(simulation_inputs),
    output:
        rinex="resources/simulations/{simulation}/observations.obs",
        gtsam="resources/simulations/{simulation}/observations_w_ss.gtsam",
        labels="resources/simulations/{simulation}/labels.parquet",
    log:
        "logs/simulate_replay/{simulation}.log",
    benchmark:
        "benchmarks/simulate_replay/{simulation}.tsv"
    wildcard_constraints:
        simulation=simulations("replay"),
    conda:
        "../envs/bcead.yaml"
    threads: compute("simulate", "threads")
    resources:
        mem_mb=compute("simulate", "mem_mb"),
        runtime=compute("simulate", "runtime"),
    message:
        "Replay {wildcards.simulation}: simulate the receiver over the real drive"
    shell:
        "bcead simulate --spec {input.spec} --out {output.rinex}"
        " --gtsam-ss {output.gtsam} --labels {output.labels} > {log} 2>&1"


rule simulate_demo:
    input:
        unpack(simulation_inputs),
    output:
        rinex="resources/simulations/{simulation}/observations.obs",
        gtsam="resources/simulations/{simulation}/observations_w_ss.gtsam",
        labels="resources/simulations/{simulation}/labels.parquet",
        nav="resources/simulations/{simulation}/nav.rnx",
        reference="resources/simulations/{simulation}/reference.xyz",
    log:
        "logs/simulate_demo/{simulation}.log",
    benchmark:
        "benchmarks/simulate_demo/{simulation}.tsv"
    wildcard_constraints:
        simulation=simulations("demo"),
    conda:
        "../envs/bcead.yaml"
    threads: compute("simulate", "threads")
    resources:
        mem_mb=compute("simulate", "mem_mb"),
        runtime=compute("simulate", "runtime"),
    message:
        "Demo {wildcards.simulation}: the embedded scenario (synthetic constellation and drive)"
    shell:
        "bcead simulate --spec {input.spec} --out {output.rinex} --nav-out {output.nav}"
        " --reference-out {output.reference} --gtsam-ss {output.gtsam}"
        " --labels {output.labels} > {log} 2>&1"
