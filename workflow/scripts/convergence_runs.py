import time

import xarray as xr

from rotorstudy.io import log_to, read_dataset, write_netcdf
from rotorstudy.study.convergence import ConvergenceOptions, rerun_speed, sample_speeds

log_to(snakemake.log[0])
options = ConvergenceOptions.from_mapping(snakemake.params.options)
coarse = read_dataset(snakemake.input.sweep)
speeds = sample_speeds(coarse, options)
print(f"{snakemake.wildcards.study}: {len(speeds)} speeds at {options.factor}x the steps per revolution", flush=True)
parts = []
for rpm in speeds:
    t0 = time.perf_counter()
    ds = rerun_speed(snakemake.params.case, coarse, rpm, options.factor, f"{snakemake.wildcards.study}/convergence",
                     classification=snakemake.params.classification)
    parts.append(ds.drop_vars([v for v in ds.data_vars if v.startswith(("final_", "start_"))]))
    print(f"{rpm:g} rpm: {time.perf_counter() - t0:.1f} s", flush=True)
out = xr.concat(parts, dim="rpm", combine_attrs="override").expand_dims(branch=["up"])
out.attrs["first_speed_start"] = "each speed from the state it started from in the study's sweep (its first branch)"
out.attrs["convergence"] = f"every {options.every}th speed of the study's first branch at {options.factor}x its steps"
write_netcdf(out, snakemake.output[0])
