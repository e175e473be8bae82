from pathlib import Path

import xarray as xr

from rotorstudy.conclusions import Claims, evaluate, evidence_from_results, read_table_rows, write_conclusions
from rotorstudy.io import code_revision, log_to
from rotorstudy.yamlio import load_yaml

log_to(snakemake.log[0])
p = snakemake.params
claims = Claims.from_file(snakemake.input.claims)
sweeps = {study: xr.load_dataset(path) for study, path in zip(p.studies, snakemake.input.sweeps)}
evidence = evidence_from_results(
    sweeps, p.roles, p.figures, load_yaml(Path(snakemake.input.paper).read_bytes()),
    sfd_tables={t: read_table_rows(path) for t, path in zip(p.tables, snakemake.input.sfd_tables)},
    critical_speeds=read_table_rows(snakemake.input.critical[0]) if snakemake.input.critical else [])
findings = evaluate(claims, evidence)
engine = sweeps[p.studies[0]].attrs.get("engine_file", "") if p.studies else ""
write_conclusions(findings, snakemake.output.table, snakemake.output.markdown, p.title,
                  f"engine {engine}; code {code_revision()}; claims {snakemake.input.claims}")
for f in findings:
    print(f"{f.id:>16} {f.verdict:>9}  {f.measured}")
