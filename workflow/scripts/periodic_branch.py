import numpy as np
import xarray as xr

from rotorstudy.io import log_to, write_netcdf
from rotorstudy.plots import periodic_branch_figure, save
from rotorstudy.study.branches import periodic_branch, write_bifurcation_table

log_to(snakemake.log[0])
p = snakemake.params
ds, rows = periodic_branch(p.case, np.asarray(p.rpms, float), snakemake.wildcards.study, locate_tol=p.locate_tol,
                          method=p.method)
write_netcdf(ds, snakemake.output.branch)
write_bifurcation_table(snakemake.output.table, rows, ds, snakemake.wildcards.study, p.locate_tol)
sweep = xr.load_dataset(snakemake.input.sweep)
save(periodic_branch_figure(ds, sweep, p.node, p.spool, snakemake.wildcards.study, rows), snakemake.output.figure)
print(f"{int(ds['converged'].sum())} of {ds.sizes['rpm']} orbits converged, {len(rows)} stability changes")
