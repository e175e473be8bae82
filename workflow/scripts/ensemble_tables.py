from rotorstudy.conclusions import read_table_rows
from rotorstudy.conclusions.ensemble import (conclusion_rows, conclusions_figure, member_quantities, quantities_figure,
                                             quantity_rows, write_ensemble_tables)
from rotorstudy.io import code_revision, log_to
from rotorstudy.plots import save

log_to(snakemake.log[0])
p = snakemake.params
members = p.members
crit = iter(snakemake.input.critical)
sfd = iter(snakemake.input.sfd)
findings, quantities = {}, {}
for m, c_path, t3_path in zip(members, snakemake.input.conclusions, snakemake.input.table3):
    findings[m] = read_table_rows(c_path)
    critical = read_table_rows(next(crit)) if snakemake.input.critical else []
    tables = {table: read_table_rows(next(sfd)) for table in p.targets.values()}
    quantities[m] = member_quantities(read_table_rows(t3_path), critical, tables, findings[m])
rows = conclusion_rows(findings)
qrows = quantity_rows(quantities)
heading = (f"The paper's claims over {len(members) - 1} ensemble members ({snakemake.input.members}; coarse grid "
           f"{p.rpm_step:g} rpm; code {code_revision()})")
write_ensemble_tables(rows, qrows, snakemake.output.conclusions, snakemake.output.quantities, snakemake.output.markdown,
                      heading)
save(conclusions_figure(rows), snakemake.output.figure, pdf=True)
save(quantities_figure(qrows), snakemake.output.spread, pdf=True)
for r in rows:
    print(f"{r['id']:>16} default {r['default']:>9}; {r['summary']}")
