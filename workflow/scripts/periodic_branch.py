import numpy as np

from rotorstudy.io import log_to, read_dataset, write_netcdf
from rotorstudy.study.branches import periodic_branch, write_bifurcation_table, write_orbit_state_table

log_to(snakemake.log[0])
p = snakemake.params
ds, rows = periodic_branch(p.case, np.asarray(p.rpms, float), snakemake.wildcards.study, locate_tol=p.locate_tol,
                          method=p.method)
write_netcdf(ds, snakemake.output.branch)
write_bifurcation_table(snakemake.output.table, rows, ds, snakemake.wildcards.study, p.locate_tol)
write_orbit_state_table(snakemake.output.states, ds, read_dataset(snakemake.input.sweep), snakemake.wildcards.study)
chaotic = sum(str(v).startswith("chaotic") for v in ds["state"].values)
print(f"{int(ds['converged'].sum())} of {ds.sizes['rpm']} orbits converged, {chaotic} speeds chaotic (no orbit "
      f"attracts), {len(rows)} stability changes")
