from rotorstudy.calibration import critical_speed_rows
from rotorstudy.io import log_to, read_dataset, write_csv
from rotorstudy.modal_energy import critical_mode_rows, table3_rows
from rotorstudy.plots import critical_modes_figure, save

log_to(snakemake.log[0])
datasets = {study: read_dataset(path) for study, path in zip(snakemake.params.studies, snakemake.input.sweeps)}
sweeps = {fig: (datasets[spec["study"]], spec) for fig, spec in snakemake.params.figures.items()}
rows = critical_speed_rows(snakemake.input.engine, sweeps)
modes, columns, shapes = critical_mode_rows(snakemake.input.engine, rows, snakemake.params.nodes)
for row, col in zip(rows, columns):
    row.update(col)
fields = list(dict.fromkeys(k for r in rows for k in r))
write_csv(snakemake.output.table, rows, fields, [
    "first critical speeds (rpm of each spool): the paper's (Sec 4.1.3); the linear resonance of the engine",
    "linearised at its static equilibrium (node y at its own spool's order, that spool's unbalances alone); and",
    "the first peak of the nonlinear run-up sweep at the same order (Figs 10a/11a configuration), sweep_fold true",
    "where the run-up drops off a hardening branch right after it. mode_*: the mode of the linearised engine",
    "that contributes most to the node's response at the linear resonance, and its largest strain-energy shares",
    "(results/tables/modal_energy.csv has every part); the Campbell crossings are in campbell_crossings.csv"])
energy = table3_rows(snakemake.input.engine, snakemake.params.nodes, snakemake.params.nodes[0]) + modes
fields = list(dict.fromkeys(k for r in energy for k in r))
write_csv(snakemake.output.energy, energy, fields, [
    "modal energy: per mode (up to 400 Hz) of the Table 3 configuration and of the linearised engine at each",
    "linearised critical speed: frequency (Hz), damping ratio, whirl at the first recorded node (+1 forward),",
    "the share of the mode's strain energy in every part (components, point masses, springs, links: they add",
    "up to 1), the kinetic shares, the recorded nodes' amplitudes (relative to the largest) and each SFD",
    "journal's motion relative to its housing (relative to the node of the critical speed); rotorstudy.modal_energy"])
save(critical_modes_figure(shapes), snakemake.output.figure, pdf=True)
print(rows)
