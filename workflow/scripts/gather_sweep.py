from rotorstudy.io import gather_sweep, log_to, write_netcdf

log_to(snakemake.log[0])
by_branch = {b: [p for p in snakemake.input.chunks if f"/{b}_chunk" in p] for b in snakemake.params.branches}
write_netcdf(gather_sweep(by_branch, study_config=dict(snakemake.config)), snakemake.output[0])
