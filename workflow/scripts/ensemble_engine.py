from rotorstudy.ensemble import EnsembleFile, write_member_engine
from rotorstudy.io import log_to

log_to(snakemake.log[0])
ensemble = EnsembleFile.from_file(snakemake.input.members, root=snakemake.params.root)
print(f"wrote {write_member_engine(ensemble, snakemake.wildcards.member, snakemake.output[0])}")
