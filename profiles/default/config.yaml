# Local runs: `snakemake --profile profiles/default` (the same as plain `snakemake -j2`).
cores: 2
rerun-incomplete: true
printshellcmds: false
# Snakemake's default ILP scheduler runs the CBC solver (two threads, up to 10 s) at every
# scheduling round; on this DAG (116 jobs, no temp files, no priorities) it took about a sixth of
# the full study's CPU time, on the cores the jobs need (-j2: 8:40 with ILP, 7:14 with greedy).
scheduler: greedy
default-resources:
  mem_mb: 1000
  runtime: 10
