from rotorstudy.comparison import write_regime_table
from rotorstudy.io import log_to, read_dataset
from rotorstudy.plots import bifurcation_figure, save

log_to(snakemake.log[0])
spec = snakemake.params.spec
ds = read_dataset(snakemake.input.sweep)
fig = bifurcation_figure(ds, spec["node"], spec["spool"], snakemake.wildcards.fig, snakemake.params.description,
                         section=spec.get("section", "common"))
save(fig, snakemake.output.figure, pdf=True)
print(write_regime_table(ds, spec["node"], spec["spool"], snakemake.output.regimes))
