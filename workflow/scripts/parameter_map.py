from rotorstudy.comparison import parameter_map_rows
from rotorstudy.io import log_to, read_dataset, write_csv
from rotorstudy.plots import parameter_map_figure, save

log_to(snakemake.log[0])
spec = snakemake.params.spec
datasets = [read_dataset(p) for p in snakemake.input.sweeps]
values, variants = [], []
for study in snakemake.params.studies:
    _, variant, index = study.split("__")
    variants.append(variant)
    values.append(spec["parameter"]["values"][int(index)])
rows = parameter_map_rows(datasets, values, variants, spec["node"], spec["spool"])
write_csv(snakemake.output.table, rows, list(rows[0]), [
    f"{spec['description']}: node {spec['node']}, speeds in rpm of {spec['spool']}",
    "backward whirl: whirl_direction < -0.5 (the orbit turns against the spin)"])
save(parameter_map_figure(datasets, values, variants, spec), snakemake.output.figure, pdf=True)
print(rows)
