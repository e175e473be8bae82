import numpy as np
import xarray as xr

from rotorstudy.io import log_to, write_csv, write_netcdf
from rotorstudy.plots import periodic_branch_figure, save
from rotorstudy.study import periodic_branch

log_to(snakemake.log[0])
p = snakemake.params
ds, rows = periodic_branch(p.case, np.asarray(p.rpms, float), snakemake.wildcards.study, locate_tol=p.locate_tol)
write_netcdf(ds, snakemake.output.branch)
fields = ["rpm", "rpm_low", "rpm_high", "type", "largest_multiplier_low", "largest_multiplier_high", "multipliers_high"]
write_csv(snakemake.output.table, rows, fields,
          [f"stability changes of the periodic orbits of {snakemake.wildcards.study} (rpm of the reference spool), "
           f"located to {p.locate_tol:g} rpm between grid speeds {p.rpms[1] - p.rpms[0]:g} rpm apart; "
           "rotorstudy.solver.shooting (Newton-GMRES shooting, Floquet multipliers)",
           f"{int(ds['converged'].sum())} of {ds.sizes['rpm']} orbits converged"])
sweep = xr.load_dataset(snakemake.input.sweep)
save(periodic_branch_figure(ds, sweep, p.node, p.spool, snakemake.wildcards.study, rows), snakemake.output.figure)
print(f"{int(ds['converged'].sum())} of {ds.sizes['rpm']} orbits converged, {len(rows)} stability changes")
