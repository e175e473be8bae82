from rotorstudy.io import log_to, read_csv, read_dataset
from rotorstudy.plots import periodic_branch_figure, save

log_to(snakemake.log[0])
p = snakemake.params
branch = read_dataset(snakemake.input.branch)
sweep = read_dataset(snakemake.input.sweep)
save(periodic_branch_figure(branch, sweep, p.node, p.spool, snakemake.wildcards.study, read_csv(snakemake.input.table)),
     snakemake.output[0])
