from rotorstudy.io import log_to, operating_point_dataset, write_netcdf
from rotorstudy.solver import build_system, case_from_dict, run_operating_point

log_to(snakemake.log[0])
system = build_system(case_from_dict(snakemake.params.case, "vc"), snakemake.params.rpm)
record, _ = run_operating_point(system)
write_netcdf(operating_point_dataset(system, record), snakemake.output[0])
print(f"{system.describe()}: {len(record.t)} samples, dt = {system.dt:.3g} s")
