from rotorstudy.io import log_to, write_netcdf
from rotorstudy.study.sfd import sfd_resonance

log_to(snakemake.log[0])
spec = snakemake.params.spec
ds = sfd_resonance(snakemake.params.case, spec["search_rpm"], spec["search_step_rpm"], spec["node"], spec["spool"],
                   f"sfd/{snakemake.wildcards.target}/resonance")
write_netcdf(ds, snakemake.output[0])
print(f"node {spec['node']} without oil film peaks at {spec['spool']} {ds.attrs['resonance_rpm']:.1f} rpm "
      f"(rotor1 {ds.attrs['resonance_reference_rpm']:.1f} rpm)")
