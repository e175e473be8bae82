# Local runs: `snakemake --profile profiles/default` (the same as plain `snakemake -j2`).
cores: 2
rerun-incomplete: true
printshellcmds: false
default-resources:
  mem_mb: 1000
  runtime: 10
