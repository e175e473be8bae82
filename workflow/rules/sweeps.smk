# Speed sweeps: one job per chunk of speeds, gathered per study, then the bifurcation figures.
rule sweep_chunk:
    input:
        engine=ENGINE,
        code=CODE,
    output:
        f"{RES}/sweeps/{{study}}/{{branch}}_chunk{{chunk}}.nc",
    wildcard_constraints:
        branch="up|down",
        chunk=r"\d+",
    params:
        case=lambda wc: case_dict(config, config["studies"][wc.study], ROOT),
        rpms=lambda wc: [float(r) for r in chunk_speeds(config, wc.branch, int(wc.chunk))],
        first_transient=config["sweep"]["first_transient_revolutions"],
        classification=config["sweep"].get("classification", {}),
    resources:
        # measured: about 0.4 s per speed on one core; ask for 12 s per speed, at least 10 min
        runtime=lambda wc: max(10, int(np.ceil(0.2 * len(chunk_speeds(config, wc.branch, int(wc.chunk)))))),
        mem_mb=1000,
    log:
        f"{RES}/logs/sweep_chunk/{{study}}/{{branch}}_chunk{{chunk}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/sweep_chunk/{{study}}/{{branch}}_chunk{{chunk}}.tsv"
    script:
        "../scripts/sweep_chunk.py"


rule gather_sweep:
    input:
        chunks=lambda wc: [f"{RES}/sweeps/{wc.study}/{b}_chunk{c}.nc" for b in branches(config) for c in chunk_ids(config)],
        code=CODE,
    output:
        f"{RES}/sweeps/{{study}}.nc",
    params:
        branches=branches(config),
    log:
        f"{RES}/logs/gather_sweep/{{study}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/gather_sweep/{{study}}.tsv"
    script:
        "../scripts/gather_sweep.py"


rule bifurcation_figure:
    input:
        sweep=lambda wc: f"{RES}/sweeps/{figure_study(wc.fig)}.nc",
        code=CODE,
    output:
        report(f"{RES}/figures/{{fig}}.png", caption="../report/bifurcation.rst", category="Bifurcation diagrams"),
    wildcard_constraints:
        fig="fig1[014567][a-d]",
    params:
        spec=lambda wc: config["studies"][figure_study(wc.fig)]["figures"][wc.fig],
        description=lambda wc: config["studies"][figure_study(wc.fig)]["description"],
    log:
        f"{RES}/logs/bifurcation_figure/{{fig}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/bifurcation_figure/{{fig}}.tsv"
    script:
        "../scripts/bifurcation_figure.py"


rule regime_table:
    input:
        sweep=lambda wc: f"{RES}/sweeps/{figure_study(wc.fig)}.nc",
        code=CODE,
    output:
        f"{RES}/tables/regimes_{{fig}}.csv",
    wildcard_constraints:
        fig="fig1[014567][a-d]",
    params:
        spec=lambda wc: config["studies"][figure_study(wc.fig)]["figures"][wc.fig],
    log:
        f"{RES}/logs/regime_table/{{fig}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/regime_table/{{fig}}.tsv"
    script:
        "../scripts/regime_table.py"


rule regimes_vs_paper:
    input:
        sweeps=[f"{RES}/sweeps/{study}.nc" for study in config["studies"]],
        paper=str(ROOT / "config" / "paper_regimes.yaml"),
        code=CODE,
    output:
        report(f"{RES}/tables/regimes_vs_paper.md", caption="../report/regimes.rst", category="Regimes"),
    params:
        studies=config["studies"],
    log:
        f"{RES}/logs/regimes_vs_paper.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/regimes_vs_paper.tsv"
    script:
        "../scripts/regimes_vs_paper.py"
