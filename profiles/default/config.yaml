# The workflow's default profile: Snakemake reads it on every run from this folder beside the
# Snakefile (`--workflow-profile none` skips it). It shows a failed job's log (a bcead job
# logs its one-line `bcead: error: <file>[:<line>]: <what was expected>`) in the terminal instead
# of "check log file(s)". Cluster profiles (profiles/slurm, ...) are given with --profile and
# merged with it.
show-failed-logs: true
# Snakemake's greedy job selection instead of its default ILP one: with the ~1100 jobs of
# `real replay demo protocol` the ILP solve at every scheduling round kept the Snakemake process
# itself at ~40 % of a core (8 of 21 CPU minutes) on 2 cores; the jobs' outputs do not depend on it.
scheduler: greedy
