from rotorstudy.io import log_to, read_dataset, write_csv, write_text
from rotorstudy.study.convergence import CONVERGENCE_FIELDS, convergence_markdown, convergence_rows, summary

log_to(snakemake.log[0])
rows = []
for study, coarse, fine in zip(snakemake.params.studies, snakemake.input.coarse, snakemake.input.fine):
    rows += convergence_rows(study, read_dataset(coarse), read_dataset(fine))
write_csv(snakemake.output.table, rows, CONVERGENCE_FIELDS, [
    "step convergence (rotorstudy.study.convergence): a sample of every study's speeds rerun from the state each",
    "started from in the study, at a multiple of its steps per revolution; per speed and recorded node the regime,",
    "the verdict and the peak-to-peak (m, the larger of x and y) at both steps, the Zienkiewicz-Xie local error",
    "estimates (share of the peak-to-peak) and the steps per revolution asked for"])
write_text(snakemake.output.markdown, convergence_markdown(rows, list(snakemake.params.studies)))
print(summary(rows))
