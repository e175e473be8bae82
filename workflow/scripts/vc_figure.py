from rotorstudy.io import log_to, read_dataset
from rotorstudy.plots import save, vc_spectra_figure

log_to(snakemake.log[0])
ds = read_dataset(snakemake.input.result)
spec = snakemake.params.spec
save(vc_spectra_figure(ds, spec["nodes"], spec["rotor"], snakemake.wildcards.fig),
     snakemake.output[0], pdf=True)
