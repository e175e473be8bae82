from pathlib import Path

from rotorstudy.io import log_to, read_dataset
from rotorstudy.plots import save, sfd_step_figure
from rotorstudy.study.sfd import no_oil_branches, sfd_efficiency_table, sfd_evaluation_rpm, write_sfd_table
from rotorstudy.yamlio import load_yaml

log_to(snakemake.log[0])
p = snakemake.params
paths = iter(snakemake.input.runs)
runs = {sp: {v: read_dataset(next(paths)) for v in p.variants} for sp in p.speeds}
paper = load_yaml(Path(snakemake.input.paper).read_bytes())[p.target_spec["table"]]["efficiency_percent"]
table = sfd_efficiency_table(runs, p.sfd, p.node, p.target_spec["spool"], paper)
speeds = {sp: sfd_evaluation_rpm(p.target_spec, p.speed_ratio, snakemake.input.engine, sp,
                                 snakemake.input.resonance) for sp in p.speeds}
write_sfd_table(table, snakemake.output.table, p.target, p.node, speeds, no_oil_branches(runs, p.node))
rpm, why = speeds["resonance"]
for step, out in zip(p.sfd["steps"], snakemake.output.figures):
    save(sfd_step_figure(runs["resonance"], p.sfd, step, p.node, p.target, rpm, why), out, pdf=True)
