import time

from rotorstudy import kernels_compiled
from rotorstudy.io import log_to, read_dataset, write_netcdf
from rotorstudy.study.sweep import ProgressLines, final_state, sweep_chunk

log_to(snakemake.log[0])
if not kernels_compiled():
    print("compiling the integrator and force kernels for this version (once; about a minute)...", flush=True)
start = None
if snakemake.input.start:
    start = final_state(read_dataset(snakemake.input.start[0]))
t0 = time.perf_counter()
ds = sweep_chunk(snakemake.params.case, snakemake.params.rpms, snakemake.params.first_max_transient,
                 f"{snakemake.wildcards.study}/{snakemake.wildcards.branch}",
                 classification=snakemake.params.classification,
                 progress=ProgressLines(len(snakemake.params.rpms)), start=start)
write_netcdf(ds, snakemake.output[0])
print(f"{len(snakemake.params.rpms)} speeds in {time.perf_counter() - t0:.1f} s")
