from rotorstudy.io import log_to, write_netcdf
from rotorstudy.study.sfd import sfd_cases, sfd_evaluation_rpm, sfd_run_up_rpms

log_to(snakemake.log[0])
wc = snakemake.wildcards
p = snakemake.params
evaluations = {}
for speed in p.speeds:
    rpm, why = sfd_evaluation_rpm(p.target, p.speed_ratio, snakemake.input.engine, speed, snakemake.input.resonance)
    evaluations[speed] = (rpm, sfd_run_up_rpms(p.target, rpm, p.speed_ratio, snakemake.input.engine),
                          {"evaluation_speed": why})
outputs = iter(snakemake.output)  # speed-major, as the rule lists them
by_variant = {v: sfd_cases(case, evaluations, f"sfd/{wc.target}/{v}") for v, case in p.cases.items()}
for speed, (rpm, _, extra) in evaluations.items():
    for variant in p.cases:
        ds = by_variant[variant][speed]
        write_netcdf(ds, next(outputs))
        print(f"{variant} at rotor1 {rpm:.0f} rpm ({extra['evaluation_speed']}): {ds.attrs['start']}; settled: "
              f"{ds.attrs['settling_verdict']} (run-up), {ds.attrs['static_settling_verdict']} (static start)",
              flush=True)
