# A cluster profile whose "cluster" is this machine: Snakemake's generic cluster executor
# (pip install snakemake-executor-plugin-cluster-generic) submits every job separately, through
# submit.sh, as a detached process; jobs share the working directory, as on a cluster's shared
# file system. It exercises the path profiles/slurm takes (tests/test_workflow_cluster.py runs a
# dataset through it), and is a template for any batch system: replace submit.sh by the
# scheduler's submit command (`qsub`, `sbatch --parsable`, ...) and cancel.sh by its cancel command.
#   snakemake --profile profiles/local-cluster demo
executor: cluster-generic
cluster-generic-submit-cmd: submit.sh      # found in this folder; prints the job id
cluster-generic-cancel-cmd: cancel.sh      # on Ctrl-C: stops the submitted jobs
jobs: 4                                    # jobs submitted at once
latency-wait: 30                           # s to wait for outputs on the shared file system
local-cores: 1                             # local rules (fetch) run in the submitting process
printshellcmds: true
