from rotorstudy.io import log_to, read_dataset
from rotorstudy.plots import response_figure, save, waterfall_figure

log_to(snakemake.log[0])
ds = read_dataset(snakemake.input.sweep)
save(response_figure(ds, snakemake.wildcards.study, snakemake.params.description), snakemake.output.response)
node = int(ds["node"].values[0])
save(waterfall_figure(ds, node, snakemake.wildcards.study, snakemake.params.description), snakemake.output.waterfall)
print(f"wrote {snakemake.output.response} and {snakemake.output.waterfall} (node {node})")
