# SLURM runs through Snakemake's executor plugin:
#   pip install -e '.[cluster]'          (snakemake-executor-plugin-slurm)
#   snakemake --profile profiles/slurm
# Set your partition (and account, or keep slurm-no-account on clusters without accounting).
executor: slurm
jobs: 100                      # jobs in the queue at once
latency-wait: 30
rerun-incomplete: true
retries: 0
slurm-status-command: squeue   # works without slurmdbd accounting (sacct would hang there)
slurm-no-account: true         # remove and set slurm_account below if your cluster needs an account
default-resources:
  slurm_partition: "CHANGE_ME"  # placeholder: your partition name (sinfo -s lists them)
  # slurm_account: "CHANGE_ME"
  runtime: 10                  # minutes
  mem_mb: 1000
  cpus_per_task: 1
# sweep_chunk asks for runtime from its chunk size (workflow/rules/sweeps.smk: 12 s per speed,
# at least 10) and mem_mb 1000; the measured peak of one chunk job is well below that.
