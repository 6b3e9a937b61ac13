# Functions that each make one Snakemake rule from a pattern; report_rule makes every
# per-dataset table and figure of REPORTS (report.smk).


def report_rule(report_name, entry):
    """Make the report rule ``report_name`` from its REPORTS entry.

    A function and not a loop's body, since Snakemake evaluates the shell expression once more
    when the job runs; in a loop that would read the last entry's command.
    """

    rule:
        name:
            report_name
        input:
            **entry["input"],
            guard=in_group,
        output:
            **report_outputs(entry["output"]),
        log:
            f"logs/{report_name}/{{group}}/{{dataset}}.log",
        benchmark:
            f"benchmarks/{report_name}/{{group}}/{{dataset}}.tsv"
        conda:
            "../envs/bcead.yaml"
        threads: 1
        resources:
            mem_mb=compute("light", "mem_mb"),
            runtime=compute("light", "runtime"),
        params:
            **out_stems(entry["output"]),
            **entry["params"],
            title=dataset_title,
        message:
            entry["message"]
        shell:
            f"{entry['shell']} > {{log}} 2>&1"
