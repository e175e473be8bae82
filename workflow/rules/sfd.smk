# Section 4.1.3: SFD parameter steps (Figs 12-13, Tables 6-7), evaluated where the observed node
# of the engine without oil film peaks (found by sweeps) and, for comparison, at the paper's speed.
SFD_SPEEDS = ["resonance", "paper"]


def _sfd_cases_seconds(target):
    return expected_seconds(f"sfd_cases/{target}", 2 * len(sfd_variant_names()))


def sfd_resonance_priority(wc):
    """Its run-up and the SFD cases that wait for the speed it finds."""
    return int(round(expected_seconds(f"sfd_resonance/{wc.target}", 20) + _sfd_cases_seconds(wc.target)))


rule sfd_resonance:
    input:
        engine=ENGINE,
        code=code("sfd_resonance"),
    output:
        f"{RES}/sfd/{{target}}/resonance.nc",
    wildcard_constraints:
        target="|".join(config["sfd"]["targets"]),
    priority: sfd_resonance_priority
    params:
        case=lambda wc: sfd_case_dict(config, HERE, "none"),
        spec=lambda wc: config["sfd"]["targets"][wc.target],
    log:
        f"{RES}/logs/sfd_resonance/{{target}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/sfd_resonance/{{target}}.tsv"
    script:
        "../scripts/sfd_resonance.py"


rule sfd_cases:
    # the variants of one target at both evaluation speeds in one job: each variant's run-ups to
    # the two speeds share the speeds their paths begin with (study.sfd.sfd_cases), and a job's
    # start-up costs about as much as one SFD run
    input:
        engine=ENGINE,
        code=code("sfd_cases"),
        resonance=f"{RES}/sfd/{{target}}/resonance.nc",
    output:
        [f"{RES}/sfd/{{target}}/{speed}/{v}.nc" for speed in SFD_SPEEDS for v in sfd_variant_names()],
    wildcard_constraints:
        target="|".join(config["sfd"]["targets"]),
    priority: lambda wc: int(round(_sfd_cases_seconds(wc.target)))
    params:
        cases={v: sfd_case_dict(config, HERE, v) for v in sfd_variant_names()},
        target=lambda wc: config["sfd"]["targets"][wc.target],
        speeds=SFD_SPEEDS,
        speed_ratio=config["defaults"].get("speed_ratio"),
    log:
        f"{RES}/logs/sfd_cases/{{target}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/sfd_cases/{{target}}.tsv"
    script:
        "../scripts/sfd_cases.py"


for _target, _spec in config["sfd"]["targets"].items():

    rule:
        name:
            f"sfd_table_{_target}"
        input:
            runs=[f"{RES}/sfd/{_target}/{sp}/{v}.nc" for sp in SFD_SPEEDS for v in sfd_variant_names()],
            resonance=f"{RES}/sfd/{_target}/resonance.nc",
            paper=str(HERE / "config" / "paper_tables.yaml"),
            engine=ENGINE,
            code=code("sfd_table"),
        output:
            table=report(f"{RES}/tables/{_spec['table']}.csv", caption="../report/sfd_table.rst", category="SFD damping",
                         subcategory=f"{_target}: node {_spec['node']}, {_spec['spool']}"),
            figures=[report(f"{RES}/figures/{_spec['figure']}{step}.png", caption="../report/sfd.rst",
                            category="SFD damping", subcategory=f"{_target}: node {_spec['node']}, {_spec['spool']}")
                     for step in config["sfd"]["steps"]],
        params:
            sfd=config["sfd"],
            target=_target,
            node=_spec["node"],
            speeds=SFD_SPEEDS,
            variants=sfd_variant_names(),
            target_spec=_spec,
            speed_ratio=config["defaults"].get("speed_ratio"),
        log:
            f"{RES}/logs/sfd_table/{_target}.log",
        benchmark:
            f"{RES}/benchmarks/snakemake/sfd_table/{_target}.tsv"
        script:
            "../scripts/sfd_table.py"
