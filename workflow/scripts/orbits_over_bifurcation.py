from rotorstudy.io import log_to, read_csv, read_dataset
from rotorstudy.plots import orbits_over_bifurcation_figure, save

log_to(snakemake.log[0])
spec = snakemake.params.spec
changes = read_csv(snakemake.input.table)
fig = orbits_over_bifurcation_figure(read_dataset(snakemake.input.sweep), read_dataset(snakemake.input.branch),
                                     spec["node"], spec["spool"], snakemake.wildcards.fig, snakemake.params.description,
                                     changes)
save(fig, snakemake.output[0], pdf=True)
print(f"{snakemake.wildcards.fig}: {len(changes)} stability changes drawn")
