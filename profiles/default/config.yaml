# The workflow's default profile: Snakemake reads it on every run from this folder beside the
# Snakefile (`--workflow-profile none` skips it). It only shows a failed job's log (a bcead job
# logs its one-line `bcead: error: <file>[:<line>]: <what was expected>`) in the terminal instead
# of "check log file(s)". Cluster profiles (profiles/slurm, ...) are given with --profile and
# merged with it.
show-failed-logs: true
