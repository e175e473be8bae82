import os
from pathlib import Path

from rotorstudy.conclusions import Claims, evaluate, evidence_from_results, read_table_rows, write_conclusions
from rotorstudy.io import code_revision, log_to, read_dataset
from rotorstudy.yamlio import load_yaml

log_to(snakemake.log[0])
p = snakemake.params
claims = Claims.from_file(snakemake.input.claims)
sweeps = {study: read_dataset(path) for study, path in zip(p.studies, snakemake.input.sweeps)}
evidence = evidence_from_results(
    sweeps, p.roles, p.figures, load_yaml(Path(snakemake.input.paper).read_bytes()),
    sfd_tables={t: read_table_rows(path) for t, path in zip(p.tables, snakemake.input.sfd_tables)},
    critical_speeds=read_table_rows(snakemake.input.critical[0]) if snakemake.input.critical else [])
findings = evaluate(claims, evidence)
# provenance that does not depend on the working directory: the engine file by its hash (its path in
# the sweeps is relative to where the study ran), the claims file as the config names it
first = sweeps[p.studies[0]].attrs if p.studies else {}
engine = f"{os.path.basename(first.get('engine_file', ''))} (sha256 {first.get('engine_sha256', '')[:16]})"
write_conclusions(findings, snakemake.output.table, snakemake.output.markdown, p.title,
                  f"engine {engine}; code {code_revision()}; claims {snakemake.config['conclusions']['claims']}")
for f in findings:
    print(f"{f.id:>16} {f.verdict:>9}  {f.measured}")
