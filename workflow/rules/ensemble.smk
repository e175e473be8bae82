# The ensemble (`snakemake -j2 ensemble`, not in the default target): every member of the ensemble
# file (config `ensemble.members`), and the engine file itself as member `default`, runs the studies
# the conclusions name on a coarser speed grid and the SFD study; then, per member, Table 3, the
# critical speeds, Tables 6-7 and the conclusions; then, across the members, how often each
# conclusion holds and how far each quantity spreads.
import yaml

ENS = config["ensemble"].get("results", f"{RES}/ensemble")
ENSEMBLE_FILE = str(HERE / config["ensemble"]["members"])
with open(ROOT / config["ensemble"]["members"]) as _f:
    _ENSEMBLE_DOC = yaml.safe_load(_f) or {}
MEMBERS = ["default"] + [m["name"] for m in _ENSEMBLE_DOC.get("members") or []]
MORRIS = bool(_ENSEMBLE_DOC.get("morris"))  # the members are the points of a Morris design
ENS_STUDIES = CONCLUSION_STUDIES
ENS_TARGETS = config.get("sfd", {"targets": {}})["targets"]
# the SFD cases' evaluation speeds (config `ensemble.sfd_speeds`): the conclusions read Tables 6-7 at
# the no-oil resonance, and the paper's speed doubles the SFD study's cost, most of a member's
ENS_SFD_SPEEDS = config["ensemble"].get("sfd_speeds", ["resonance"])


def member_engine(member):
    return ENGINE if member == "default" else f"{ENS}/{member}/engine.yaml"


def member_case(case, member):
    """A study's or SFD variant's case with the member's engine."""
    return dict(case, engine=member_engine(member))


def ensemble_rpms(study):
    """The study's speed range on the ensemble's coarser grid (config `ensemble.sweep.rpm_step`)."""
    sw = sweep_settings(config, study)
    step = float(config["ensemble"]["sweep"]["rpm_step"])
    n = int(round((sw["rpm_stop"] - sw["rpm_start"]) / step))
    return [float(sw["rpm_start"] + k * step) for k in range(n + 1)]


wildcard_constraints:
    member="|".join(MEMBERS),


rule ensemble_engine:
    input:
        members=ENSEMBLE_FILE,
        engine=ENGINE,
        code=code("ensemble_engine"),
    output:
        f"{ENS}/{{member}}/engine.yaml",
    params:
        root=str(HERE),  # the project root the ensemble file's paths are relative to
    wildcard_constraints:
        member="|".join(MEMBERS[1:]) or "no-member",
    log:
        f"{ENS}/logs/{{member}}/ensemble_engine.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/ensemble_engine.tsv"
    script:
        "../scripts/ensemble_engine.py"


rule ensemble_sweep_chunk:
    # one chunk per member and study: the coarse run-up of the study in one job
    input:
        engine=lambda wc: member_engine(wc.member),
        code=code("sweep_chunk"),
        start=[],
    output:
        f"{ENS}/{{member}}/sweeps/{{study}}/{{branch}}_chunk{{chunk}}.nc",
    wildcard_constraints:
        branch="up",
        chunk="0",
        study="|".join(ENS_STUDIES),
    params:
        case=lambda wc: member_case(case_dict(config, STUDIES[wc.study], HERE), wc.member),
        rpms=lambda wc: ensemble_rpms(wc.study),
        first_max_transient=lambda wc: sweep_settings(config, wc.study)["first_max_transient_revolutions"],
        classification=lambda wc: sweep_settings(config, wc.study).get("classification", {}),
    log:
        f"{ENS}/logs/{{member}}/sweep_chunk/{{study}}/{{branch}}_chunk{{chunk}}.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/sweep_chunk/{{study}}/{{branch}}_chunk{{chunk}}.tsv"
    script:
        "../scripts/sweep_chunk.py"


rule ensemble_gather_sweep:
    input:
        chunks=[f"{ENS}/{{member}}/sweeps/{{study}}/up_chunk0.nc"],
        code=code("gather_sweep"),
    output:
        f"{ENS}/{{member}}/sweeps/{{study}}.nc",
    wildcard_constraints:
        study="|".join(ENS_STUDIES),
    params:
        branches=["up"],
    log:
        f"{ENS}/logs/{{member}}/gather_sweep/{{study}}.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/gather_sweep/{{study}}.tsv"
    script:
        "../scripts/gather_sweep.py"


rule ensemble_table3:
    input:
        engine=lambda wc: member_engine(wc.member),
        code=code("table3"),
    output:
        table=f"{ENS}/{{member}}/tables/table3.csv",
        modes=f"{ENS}/{{member}}/figures/fig07_modes.png",
    log:
        f"{ENS}/logs/{{member}}/table3.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/table3.tsv"
    script:
        "../scripts/table3.py"


rule ensemble_critical_speeds:
    input:
        engine=lambda wc: member_engine(wc.member),
        sweeps=lambda wc: [f"{ENS}/{wc.member}/sweeps/{s}.nc" for s in CRITICAL_STUDIES],
        code=code("critical_speeds"),
    output:
        table=f"{ENS}/{{member}}/tables/critical_speeds.csv",
        energy=f"{ENS}/{{member}}/tables/modal_energy.csv",
        figure=f"{ENS}/{{member}}/figures/critical_modes.png",
    params:
        nodes=CRITICAL_NODES,
        studies=CRITICAL_STUDIES,
        figures=CRITICAL_FIGURE_SPECS,
    log:
        f"{ENS}/logs/{{member}}/critical_speeds.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/critical_speeds.tsv"
    script:
        "../scripts/critical_speeds.py"


rule ensemble_sfd_resonance:
    input:
        engine=lambda wc: member_engine(wc.member),
        code=code("sfd_resonance"),
    output:
        f"{ENS}/{{member}}/sfd/{{target}}/resonance.nc",
    params:
        case=lambda wc: member_case(sfd_case_dict(config, HERE, "none"), wc.member),
        spec=lambda wc: ENS_TARGETS[wc.target],
    log:
        f"{ENS}/logs/{{member}}/sfd_resonance/{{target}}.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/sfd_resonance/{{target}}.tsv"
    script:
        "../scripts/sfd_resonance.py"


rule ensemble_sfd_cases:
    input:
        engine=lambda wc: member_engine(wc.member),
        code=code("sfd_cases"),
        resonance=f"{ENS}/{{member}}/sfd/{{target}}/resonance.nc",
    output:
        [f"{ENS}/{{member}}/sfd/{{target}}/{speed}/{v}.nc" for speed in ENS_SFD_SPEEDS for v in sfd_variant_names()],
    params:
        cases=lambda wc: {v: member_case(sfd_case_dict(config, HERE, v), wc.member) for v in sfd_variant_names()},
        target=lambda wc: ENS_TARGETS[wc.target],
        speeds=ENS_SFD_SPEEDS,
        speed_ratio=config["defaults"].get("speed_ratio"),
    log:
        f"{ENS}/logs/{{member}}/sfd_cases/{{target}}.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/sfd_cases/{{target}}.tsv"
    script:
        "../scripts/sfd_cases.py"


rule ensemble_sfd_table:
    input:
        runs=lambda wc: [f"{ENS}/{wc.member}/sfd/{wc.target}/{sp}/{v}.nc" for sp in ENS_SFD_SPEEDS
                         for v in sfd_variant_names()],
        resonance=f"{ENS}/{{member}}/sfd/{{target}}/resonance.nc",
        paper=str(HERE / "config" / "paper_tables.yaml"),
        engine=lambda wc: member_engine(wc.member),
        code=code("sfd_table"),
    output:
        table=f"{ENS}/{{member}}/sfd/{{target}}/table.csv",
        figures=[f"{ENS}/{{member}}/sfd/{{target}}/figure_{step}.png" for step in config["sfd"]["steps"]],
    params:
        sfd=config["sfd"],
        target=lambda wc: wc.target,
        node=lambda wc: ENS_TARGETS[wc.target]["node"],
        speeds=ENS_SFD_SPEEDS,
        variants=sfd_variant_names(),
        target_spec=lambda wc: ENS_TARGETS[wc.target],
        speed_ratio=config["defaults"].get("speed_ratio"),
    log:
        f"{ENS}/logs/{{member}}/sfd_table/{{target}}.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/sfd_table/{{target}}.tsv"
    script:
        "../scripts/sfd_table.py"


rule ensemble_conclusions:
    input:
        sweeps=lambda wc: [f"{ENS}/{wc.member}/sweeps/{s}.nc" for s in CONCLUSION_STUDIES],
        sfd_tables=lambda wc: [f"{ENS}/{wc.member}/sfd/{t}/table.csv" for t in ENS_TARGETS],
        critical=lambda wc: [f"{ENS}/{wc.member}/tables/critical_speeds.csv"] if CRITICAL_STUDIES else [],
        claims=str(HERE / config["conclusions"]["claims"]),
        paper=str(HERE / "config" / "paper_regimes.yaml"),
        code=code("conclusions"),
    output:
        table=f"{ENS}/{{member}}/tables/conclusions.csv",
        markdown=f"{ENS}/{{member}}/tables/conclusions.md",
    params:
        studies=CONCLUSION_STUDIES,
        tables=[t["table"] for t in ENS_TARGETS.values()],
        roles=config["conclusions"]["roles"],
        figures=CONCLUSION_FIGURES,
        title=lambda wc: f"The paper's conclusions measured on ensemble member {wc.member} (coarse grid)",
    log:
        f"{ENS}/logs/{{member}}/conclusions.log",
    benchmark:
        f"{ENS}/benchmarks/{{member}}/conclusions.tsv"
    script:
        "../scripts/conclusions.py"


rule ensemble_tables:
    input:
        members=ENSEMBLE_FILE,
        conclusions=[f"{ENS}/{m}/tables/conclusions.csv" for m in MEMBERS],
        table3=[f"{ENS}/{m}/tables/table3.csv" for m in MEMBERS],
        critical=[f"{ENS}/{m}/tables/critical_speeds.csv" for m in MEMBERS] if CRITICAL_STUDIES else [],
        sfd=[f"{ENS}/{m}/sfd/{t}/table.csv" for m in MEMBERS for t in ENS_TARGETS],
        code=code("ensemble_tables"),
    output:
        conclusions=report(f"{ENS}/tables/ensemble_conclusions.csv", caption="../report/ensemble.rst", category="Ensemble",
                           subcategory="Members and conclusions"),
        quantities=report(f"{ENS}/tables/ensemble_quantities.csv", caption="../report/ensemble.rst", category="Ensemble",
                          subcategory="Members and conclusions"),
        markdown=report(f"{ENS}/tables/ensemble.md", caption="../report/ensemble.rst", category="Ensemble",
                        subcategory="Members and conclusions"),
        figure=report(f"{ENS}/figures/ensemble_conclusions.png", caption="../report/ensemble.rst", category="Ensemble",
                      subcategory="Members and conclusions"),
        spread=report(f"{ENS}/figures/ensemble_quantities.png", caption="../report/ensemble.rst", category="Ensemble",
                      subcategory="Members and conclusions"),
    params:
        members=MEMBERS,
        targets={name: t["table"] for name, t in ENS_TARGETS.items()},
        rpm_step=config["ensemble"]["sweep"]["rpm_step"],
    log:
        f"{ENS}/logs/ensemble_tables.log",
    benchmark:
        f"{ENS}/benchmarks/ensemble_tables.tsv"
    script:
        "../scripts/ensemble_tables.py"


rule ensemble_sensitivity:
    # a Morris ensemble's screening: each claim's numbers against each factor (rotorstudy.sensitivity)
    input:
        members=ENSEMBLE_FILE,
        conclusions=[f"{ENS}/{m}/tables/conclusions.csv" for m in MEMBERS[1:]],
        code=code("ensemble_sensitivity"),
    output:
        report(f"{ENS}/tables/ensemble_sensitivity.csv", caption="../report/ensemble.rst", category="Ensemble",
               subcategory="Sensitivity to the reconstructed factors"),
    params:
        root=str(HERE),
        members=MEMBERS[1:],
    log:
        f"{ENS}/logs/ensemble_sensitivity.log",
    benchmark:
        f"{ENS}/benchmarks/ensemble_sensitivity.tsv"
    script:
        "../scripts/ensemble_sensitivity.py"


rule ensemble:
    input:
        rules.ensemble_tables.output,
        [f"{ENS}/tables/ensemble_sensitivity.csv"] if MORRIS else [],
