from rotorstudy.io import log_to
from rotorstudy.linear import plot_campbell, write_critical_speeds

log_to(snakemake.log[0])
critical = plot_campbell(snakemake.input.engine, snakemake.output.figure, rpm_max=snakemake.params.rpm_max,
                         speed_ratio=snakemake.params.speed_ratio)
write_critical_speeds(critical, snakemake.output.critical)
print(critical)
