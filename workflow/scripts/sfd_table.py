import xarray as xr

from rotorstudy.io import log_to
from rotorstudy.plots import save, sfd_step_figure
from rotorstudy.study import sfd_efficiency_table, write_sfd_table

log_to(snakemake.log[0])
p = snakemake.params
runs = {v: xr.load_dataset(path) for v, path in zip(p.variants, snakemake.input.runs)}
table = sfd_efficiency_table(runs, p.sfd, p.node)
write_sfd_table(table, snakemake.output.table, p.target, p.node, p.rpm)
for step, out in zip(p.sfd["steps"], snakemake.output.figures):
    save(sfd_step_figure(runs, p.sfd, step, p.node, p.target, p.rpm), out, pdf=True)
