from rotorstudy.io import log_to
from rotorstudy.linear import plot_mode_shapes, write_table3

log_to(snakemake.log[0])
rows = write_table3(snakemake.input.engine, snakemake.output.table)
print(rows)
plot_mode_shapes(snakemake.input.engine, snakemake.output.modes)
