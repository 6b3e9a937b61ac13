# Tables and figures under results/<group>/<dataset>/ (bcead report), and the summary per target.


wildcard_constraints:
    group="[a-z][a-z0-9_-]*",
    dataset="[A-Za-z][A-Za-z0-9_]*",


rule stats_table:
    input:
        in_group,
        runs("summary"),
    output:
        csv=report(
            "results/{group}/{dataset}/stats_{dataset}.csv",
            caption="../report/stats.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        md="results/{group}/{dataset}/stats_{dataset}.md",
        tex="results/{group}/{dataset}/stats_{dataset}.tex",
        extra_csv=report(
            "results/{group}/{dataset}/stats_extra_{dataset}.csv",
            caption="../report/stats_extra.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        extra_md="results/{group}/{dataset}/stats_extra_{dataset}.md",
        extra_tex="results/{group}/{dataset}/stats_extra_{dataset}.tex",
    log:
        "logs/stats_table/{group}/{dataset}.log",
    benchmark:
        "benchmarks/stats_table/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        runs=lambda wildcards: pairs(PLAN.run_files(wildcards.dataset, "summary")),
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.csv.removesuffix(".csv"),
        extra_stem=lambda wildcards, output: output.extra_csv.removesuffix(".csv"),
        decimals=config["report"]["decimals"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Statistic tables of {wildcards.dataset}"
    shell:
        "bcead report stats --summary {params.runs} --title {params.title:q}"
        " --out-stem {params.stem} --extra-stem {params.extra_stem}"
        " --decimals {params.decimals} --csv-decimals {params.csv_decimals} > {log} 2>&1"


rule box_plot:
    input:
        in_group,
        runs("errors"),
    output:
        png=report(
            "results/{group}/{dataset}/boxplot_{dataset}.png",
            caption="../report/boxplot.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        pdf="results/{group}/{dataset}/boxplot_{dataset}.pdf",
        csv="results/{group}/{dataset}/boxplot_{dataset}.csv",
    log:
        "logs/box_plot/{group}/{dataset}.log",
    benchmark:
        "benchmarks/box_plot/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        runs=lambda wildcards: pairs(PLAN.run_files(wildcards.dataset, "errors")),
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.png.removesuffix(".png"),
        dpi=config["report"]["dpi"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Box plot of {wildcards.dataset}"
    shell:
        "bcead report boxplot --errors {params.runs} --title {params.title:q}"
        " --out-stem {params.stem} --dpi {params.dpi}"
        " --csv-decimals {params.csv_decimals} > {log} 2>&1"


rule ground_trace:
    input:
        reference=reference_file,
        errors=trace_errors,
        guard=in_group,
    output:
        png=report(
            "results/{group}/{dataset}/trace_{dataset}.png",
            caption="../report/trace.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        pdf="results/{group}/{dataset}/trace_{dataset}.pdf",
        csv="results/{group}/{dataset}/trace_{dataset}.csv",
    log:
        "logs/ground_trace/{group}/{dataset}.log",
    benchmark:
        "benchmarks/ground_trace/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        runs=trace_option,
        fmt=lambda wildcards: spec(wildcards).reference_format,
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.png.removesuffix(".png"),
        dpi=config["report"]["dpi"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Ground trace of {wildcards.dataset}"
    shell:
        "bcead report trace --reference {input.reference:q} --reference-format {params.fmt}"
        " {params.runs} --title {params.title:q} --out-stem {params.stem}"
        " --dpi {params.dpi} --csv-decimals {params.csv_decimals} > {log} 2>&1"


rule feature_table:
    input:
        diagnostics="resources/estimates/{dataset}/bce-ad.diagnostics.json",
        guard=in_group,
    output:
        csv=report(
            "results/{group}/{dataset}/features_{dataset}.csv",
            caption="../report/features.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        md="results/{group}/{dataset}/features_{dataset}.md",
        tex="results/{group}/{dataset}/features_{dataset}.tex",
        png=report(
            "results/{group}/{dataset}/features_grid_{dataset}.png",
            caption="../report/features.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        pdf="results/{group}/{dataset}/features_grid_{dataset}.pdf",
        grid_csv="results/{group}/{dataset}/features_grid_{dataset}.csv",
    log:
        "logs/feature_table/{group}/{dataset}.log",
    benchmark:
        "benchmarks/feature_table/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.csv.removesuffix(".csv"),
        figure_stem=lambda wildcards, output: output.png.removesuffix(".png"),
        dpi=config["report"]["dpi"],
    message:
        "Features selected by BCE-AD per iteration on {wildcards.dataset}"
    shell:
        "bcead report features --diagnostics {input.diagnostics} --title {params.title:q}"
        " --out-stem {params.stem} --figure-stem {params.figure_stem} --dpi {params.dpi}"
        " > {log} 2>&1"


rule partitions:
    input:
        bce="resources/estimates/{dataset}/bce.measurements.parquet",
        bce_ad="resources/estimates/{dataset}/bce-ad.measurements.parquet",
        guard=in_group,
    output:
        png=report(
            "results/{group}/{dataset}/partitions_{dataset}.png",
            caption="../report/partitions.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        pdf="results/{group}/{dataset}/partitions_{dataset}.pdf",
        csv="results/{group}/{dataset}/partitions_{dataset}.csv",
    log:
        "logs/partitions/{group}/{dataset}.log",
    benchmark:
        "benchmarks/partitions/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.png.removesuffix(".png"),
        dpi=config["report"]["dpi"],
        max_points=config["report"]["max_scatter_points"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Final partitions of BCE and BCE-AD on {wildcards.dataset}"
    shell:
        "bcead report partitions --measurements bce={input.bce} bce-ad={input.bce_ad}"
        " --title {params.title:q} --out-stem {params.stem} --dpi {params.dpi}"
        " --max-points {params.max_points} --csv-decimals {params.csv_decimals}"
        " > {log} 2>&1"


rule domains:
    input:
        measurements="resources/estimates/{dataset}/bce-ad.measurements.parquet",
        labels=simulated_labels,
        guard=in_group,
    output:
        png=report(
            "results/{group}/{dataset}/domains_{dataset}.png",
            caption="../report/domains.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        pdf="results/{group}/{dataset}/domains_{dataset}.pdf",
        csv="results/{group}/{dataset}/domains_{dataset}.csv",
    log:
        "logs/domains/{group}/{dataset}.log",
    benchmark:
        "benchmarks/domains/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        labels=lambda wildcards, input: (
            f"--labels {input.labels}" if input.labels else ""
        ),
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.png.removesuffix(".png"),
        dpi=config["report"]["dpi"],
        max_points=config["report"]["max_scatter_points"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Residual vs augmented domain on {wildcards.dataset}"
    shell:
        "bcead report domains --measurements {input.measurements} {params.labels}"
        " --title {params.title:q} --out-stem {params.stem} --dpi {params.dpi}"
        " --max-points {params.max_points} --csv-decimals {params.csv_decimals}"
        " > {log} 2>&1"


rule faults:
    input:
        labels=simulated_labels,
        measurements=runs("measurements"),
        guard=in_group,
    output:
        csv=report(
            "results/{group}/{dataset}/faults_{dataset}.csv",
            caption="../report/faults.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        md="results/{group}/{dataset}/faults_{dataset}.md",
        tex="results/{group}/{dataset}/faults_{dataset}.tex",
    log:
        "logs/faults/{group}/{dataset}.log",
    benchmark:
        "benchmarks/faults/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        runs=lambda wildcards: pairs(PLAN.run_files(wildcards.dataset, "measurements")),
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.csv.removesuffix(".csv"),
        decimals=config["report"]["decimals"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Down-weighted measurements vs injected faults on {wildcards.dataset}"
    shell:
        "bcead report faults --labels {input.labels} --measurements {params.runs}"
        " --title {params.title:q} --out-stem {params.stem}"
        " --decimals {params.decimals} --csv-decimals {params.csv_decimals} > {log} 2>&1"


rule code_errors:
    input:
        observations="resources/observations/{dataset}.parquet",
        reference=reference_file,
        guard=in_group,
    output:
        csv=report(
            "results/{group}/{dataset}/code_errors_{dataset}.csv",
            caption="../report/code_errors.rst",
            category="{group}",
            subcategory="{dataset}",
        ),
        md="results/{group}/{dataset}/code_errors_{dataset}.md",
        tex="results/{group}/{dataset}/code_errors_{dataset}.tex",
    log:
        "logs/code_errors/{group}/{dataset}.log",
    benchmark:
        "benchmarks/code_errors/{group}/{dataset}.tsv"
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        fmt=lambda wildcards: spec(wildcards).reference_format,
        tolerance=config["evaluation"]["tolerance_s"],
        title=lambda wildcards: spec(wildcards).title,
        stem=lambda wildcards, output: output.csv.removesuffix(".csv"),
        decimals=config["report"]["decimals"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Code errors at the reference on {wildcards.dataset}"
    shell:
        "bcead report errors --observations {input.observations}"
        " --reference {input.reference:q} --reference-format {params.fmt}"
        " --tolerance {params.tolerance} --title {params.title:q} --out-stem {params.stem}"
        " --decimals {params.decimals} --csv-decimals {params.csv_decimals} > {log} 2>&1"


rule summary:
    input:
        runs=lambda wildcards: list(PLAN.summary_runs(wildcards.stem).values()),
        specs=lambda wildcards: PLAN.summary_specs(wildcards.stem),
    output:
        csv=report(
            "results/{stem}.csv",
            caption="../report/summary.rst",
            category="summaries",
        ),
        md="results/{stem}.md",
        tex="results/{stem}.tex",
    log:
        "logs/summary/{stem}.log",
    benchmark:
        "benchmarks/summary/{stem}.tsv"
    wildcard_constraints:
        stem="summary_[A-Za-z0-9_]+",
    conda:
        "../envs/bcead.yaml"
    threads: 1
    resources:
        mem_mb=compute("light", "mem_mb"),
        runtime=compute("light", "runtime"),
    params:
        runs=lambda wildcards: pairs(PLAN.summary_runs(wildcards.stem)),
        specs=lambda wildcards, input: option("--specs", input.specs),
        title=lambda wildcards: f"Summary of target '{wildcards.stem.removeprefix('summary_')}'",
        out_stem=lambda wildcards, output: output.csv.removesuffix(".csv"),
        decimals=config["report"]["decimals"],
        csv_decimals=config["report"]["csv_decimals"],
    message:
        "Summary table {wildcards.stem}"
    shell:
        "bcead report summary --summary {params.runs} --title {params.title:q}"
        " {params.specs} --out-stem {params.out_stem} --decimals {params.decimals}"
        " --csv-decimals {params.csv_decimals} > {log} 2>&1"
