# Section 4.1.3: SFD parameter steps at the first critical speeds (Figs 12-13, Tables 6-7).


rule sfd_case:
    input:
        engine=ENGINE,
        code=CODE,
    output:
        f"{RES}/sfd/{{target}}/{{variant}}.nc",
    wildcard_constraints:
        target="|".join(config["sfd"]["targets"]),
        variant="none|[a-z][0-9]+",
    params:
        case=lambda wc: sfd_case_dict(config, ROOT, wc.variant),
        rpm=lambda wc: sfd_target_rpm(config, wc.target),
    log:
        f"{RES}/logs/sfd_case/{{target}}/{{variant}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/sfd_case/{{target}}/{{variant}}.tsv"
    script:
        "../scripts/sfd_case.py"


for _target, _spec in config["sfd"]["targets"].items():

    rule:
        name:
            f"sfd_table_{_target}"
        input:
            runs=[f"{RES}/sfd/{_target}/{v}.nc" for v in sfd_variant_names()],
            code=CODE,
        output:
            table=f"{RES}/tables/{_spec['table']}.csv",
            figures=[report(f"{RES}/figures/{_spec['figure']}{step}.png", caption="../report/sfd.rst",
                            category="SFD damping") for step in config["sfd"]["steps"]],
        params:
            sfd=config["sfd"],
            target=_target,
            node=_spec["node"],
            rpm=sfd_target_rpm(config, _target),
            variants=sfd_variant_names(),
        log:
            f"{RES}/logs/sfd_table/{_target}.log",
        benchmark:
            f"{RES}/benchmarks/snakemake/sfd_table/{_target}.tsv"
        script:
            "../scripts/sfd_table.py"
