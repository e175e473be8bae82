from rotorstudy.io import log_to, write_netcdf
from rotorstudy.study.sweep import operating_point

log_to(snakemake.log[0])
ds, system, record = operating_point(snakemake.params.case, snakemake.params.rpm, "vc")
write_netcdf(ds, snakemake.output[0])
print(f"{system.describe()}: {len(record.t)} samples, dt = {system.dt:.3g} s")
