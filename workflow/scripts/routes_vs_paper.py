from pathlib import Path

from rotorstudy.comparison import ROUTE_FIELDS, route_rows
from rotorstudy.io import log_to, read_csv, read_dataset, spool_speed_per_rpm, write_csv
from rotorstudy.study.branches import branch_points
from rotorstudy.yamlio import load_yaml

log_to(snakemake.log[0])
paper = load_yaml(Path(snakemake.input.paper).read_bytes())
orbit_studies = list(snakemake.params.orbit_studies)
rows = []
for study, spec in snakemake.params.studies.items():
    for fig, f in spec["figures"].items():
        routes = (paper.get(fig) or {}).get("routes", [])
        if not routes:
            continue
        changes = branch_range = points = None
        factor = 1.0
        if study in orbit_studies:
            k = orbit_studies.index(study)
            sweep = read_dataset(snakemake.input.sweeps[k])
            factor = spool_speed_per_rpm(sweep, f["spool"])
            branch = read_dataset(snakemake.input.branches[k])
            ok = branch["rpm"].values[branch["converged"].values.astype(bool)]
            branch_range = (float(ok.min()) * factor, float(ok.max()) * factor) if len(ok) else None
            changes = read_csv(snakemake.input.tables[k])
            points = branch_points(branch, factor, sweep)  # one story per speed: the sweep's names
        rows += route_rows(fig, study, routes, changes, factor, branch_range, points)
write_csv(snakemake.output[0], rows, ROUTE_FIELDS, [
    "the bifurcations the paper's Section 4 names (config/paper_regimes.yaml, speeds of the figure's rotor, rpm)",
    "beside the stability changes of the study's periodic branch (results/tables/bifurcations_<study>.csv);",
    "comparison only: nothing in the model is tuned to these"])
print(f"{len(rows)} routes of the paper compared")
