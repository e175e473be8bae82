import xarray as xr

from rotorstudy.comparison import write_regime_table
from rotorstudy.io import log_to

log_to(snakemake.log[0])
spec = snakemake.params.spec
rows = write_regime_table(xr.load_dataset(snakemake.input.sweep), spec["node"], spec["spool"], snakemake.output[0])
print(rows)
