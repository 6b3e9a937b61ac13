#!/usr/bin/env bash
# Submit one Snakemake job script: run it as a detached process (its own session) and print its
# process id, the job id Snakemake keeps. Snakemake calls `submit.sh <jobscript>`; the job script
# marks its end in .snakemake/tmp.*/ (finished or failed), which Snakemake polls, as on a cluster.
set -euo pipefail
jobscript="${*: -1}"
mkdir -p logs/cluster
setsid bash "$jobscript" > "logs/cluster/$(basename "$jobscript").log" 2>&1 < /dev/null &
echo "$!"
