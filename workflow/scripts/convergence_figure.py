from rotorstudy.io import log_to, read_dataset
from rotorstudy.plots import bifurcation_figure, save
from rotorstudy.study.convergence import changed_speeds, read_rows

log_to(snakemake.log[0])
spec = snakemake.params.spec
ds = read_dataset(snakemake.input.sweep)
marked = changed_speeds(read_rows(snakemake.input.table), snakemake.params.study)
fig = bifurcation_figure(ds, spec["node"], spec["spool"], snakemake.wildcards.fig, snakemake.params.description,
                         section=spec.get("section", "common"), marked=marked)
save(fig, snakemake.output[0])
print(f"{len(marked)} speeds marked: {marked}")
