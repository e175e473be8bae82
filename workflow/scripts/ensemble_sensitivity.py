import json

from rotorstudy.conclusions import read_table_rows
from rotorstudy.ensemble import EnsembleFile
from rotorstudy.io import log_to, write_csv
from rotorstudy.sensitivity import MorrisOptions, ensemble_factors, member_points, sensitivity_rows

log_to(snakemake.log[0])
ens = EnsembleFile.from_file(snakemake.input.members, root=snakemake.params.root)
factors = ensemble_factors(ens)
members = [ens.member(m) for m in snakemake.params.members]
opts = MorrisOptions(trajectories=int(ens.morris["trajectories"]), levels=int(ens.morris["levels"]),
                     seed=int(ens.morris["seed"]))
numbers = [{r["id"]: json.loads(r["numbers"] or "{}") for r in read_table_rows(path)}
           for path in snakemake.input.conclusions]
rows = sensitivity_rows(factors, member_points(factors, members), numbers, opts)
write_csv(snakemake.output[0], rows, ["claim", "number", "factor", "mu_star", "mu_star_conf", "mu", "sigma", "note"], [
    f"Morris screening of {len(factors)} factors over {len(members)} engines ({snakemake.input.members}): per claim's "
    "measured number, mu_star (mean |elementary effect|: the number's change across the factor's screened range), "
    "its 95 % half-width, mu, sigma (rotorstudy.sensitivity; SALib)"])
print(f"{len(rows)} rows")
