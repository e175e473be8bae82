# rotorstudy: the paper's Sections 3-4 from config/config.yaml.
#   snakemake -j2                      everything (figures, tables, gathered sweeps)
#   snakemake results/figures/fig16a.png   one figure and what it needs
import os
from pathlib import Path

# one BLAS thread per job: the jobs' matrix-vector products are small, and idle
# OpenBLAS threads spin on the core the other job needs
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

report: "workflow/report/workflow.rst"

# the paper's study by default; `--configfile other.yaml` replaces it, and
# `--configfile config/config.yaml changes.yaml` merges changes.yaml over it (later files win, key by key)
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/modal.smk"
include: "workflow/rules/sweeps.smk"
include: "workflow/rules/convergence.smk"  # `snakemake -j2 convergence`: a sample of speeds at a finer step


# the varying-compliance runs (Figs 8-9) and the SFD design study (Tables 6-7) are optional sections
if "vc" in config:

    include: "workflow/rules/vc.smk"


if "sfd" in config:

    include: "workflow/rules/sfd.smk"


# the paper's conclusions as criteria on the study's results (needs the paper's outputs)
if "conclusions" in config and config.get("paper", True):

    include: "workflow/rules/conclusions.smk"

    # the ensemble of plausible engines: `snakemake -j2 ensemble` (needs the conclusions and the SFD study)
    if "ensemble" in config and "sfd" in config:

        include: "workflow/rules/ensemble.smk"


rule all:
    input:
        all_outputs(),


# what the study reached, in the command's own output (not only in the chunk logs and figures)
onsuccess:
    print(outcome_summary())
