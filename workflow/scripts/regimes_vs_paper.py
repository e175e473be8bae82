from pathlib import Path

from rotorstudy.comparison import compare_with_paper, figure_regimes, verdict_count, write_comparison_markdown
from rotorstudy.io import log_to, read_dataset, unsettled
from rotorstudy.yamlio import load_yaml

log_to(snakemake.log[0])
paper = load_yaml(Path(snakemake.input.paper).read_bytes())
comparisons = []
for path, (study, spec) in zip(snakemake.input.sweeps, snakemake.params.studies.items()):
    ds = read_dataset(path)
    for fig, f in spec["figures"].items():
        speeds, labels = figure_regimes(ds, f["node"], f["spool"])
        c = compare_with_paper(fig, speeds, labels, paper.get(fig, {}))
        c["unsettled"] = int(unsettled(ds.isel(branch=0)).sum())
        c["periodic_at_nodes"] = int(verdict_count(ds.isel(branch=0), "periodic_at_nodes"))
        comparisons.append(c)
write_comparison_markdown(sorted(comparisons, key=lambda c: c["figure"]), snakemake.output[0])
