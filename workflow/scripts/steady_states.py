from pathlib import Path

from rotorstudy.comparison import write_steady_states, write_verdict_explanations
from rotorstudy.io import log_to, read_dataset

log_to(snakemake.log[0])
datasets = {Path(p).stem: read_dataset(p) for p in snakemake.input.sweeps}
for row in write_steady_states(datasets, snakemake.output.table):
    print(row)
rows = write_verdict_explanations(datasets, snakemake.output.explanations)
print(f"{len(rows)} speeds not settled with every recorded node period-n: {snakemake.output.explanations}")
