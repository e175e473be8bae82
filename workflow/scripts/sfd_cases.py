from rotorstudy.io import log_to, write_netcdf
from rotorstudy.study.sfd import sfd_case, sfd_evaluation_rpm, sfd_run_up_rpms

log_to(snakemake.log[0])
wc = snakemake.wildcards
p = snakemake.params
rpm, why = sfd_evaluation_rpm(p.target, p.speed_ratio, snakemake.input.engine, wc.speed,
                              snakemake.input.resonance[0] if snakemake.input.resonance else None)
ramp = sfd_run_up_rpms(p.target, rpm, p.speed_ratio, snakemake.input.engine)
for (variant, case), out in zip(p.cases.items(), snakemake.output):
    ds = sfd_case(case, rpm, ramp, f"sfd/{wc.target}/{wc.speed}/{variant}", {"evaluation_speed": why})
    write_netcdf(ds, out)
    print(f"{variant} at rotor1 {rpm:.0f} rpm ({why}): {ds.attrs['start']}; settled: "
          f"{ds.attrs['settling_verdict']} (run-up), {ds.attrs['static_settling_verdict']} (static start)", flush=True)
