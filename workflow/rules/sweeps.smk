# Speed sweeps: one job per chunk of speeds, gathered per study, then the bifurcation figures.
rule sweep_chunk:
    input:
        engine=ENGINE,
        code=code("sweep_chunk"),
        # chained chunks: the chunk before in the same direction, whose final state this one starts from
        start=lambda wc: previous_chunk(wc.study, wc.branch, int(wc.chunk)),
    output:
        f"{RES}/sweeps/{{study}}/{{branch}}_chunk{{chunk}}.nc",
    wildcard_constraints:
        branch="up|down",
        chunk=r"\d+",
    params:
        case=lambda wc: case_dict(config, STUDIES[wc.study], HERE),
        rpms=lambda wc: [float(r) for r in chunk_speeds(config, wc.branch, int(wc.chunk), wc.study)],
        first_max_transient=lambda wc: sweep_settings(config, wc.study)["first_max_transient_revolutions"],
        classification=lambda wc: sweep_settings(config, wc.study).get("classification", {}),
    priority: chunk_priority  # the chains with the most work left first (common.smk)
    resources:
        # measured: about 0.5 s per speed on one core; ask for 12 s per speed, at least 10 min
        runtime=lambda wc: max(10, int(np.ceil(0.2 * len(chunk_speeds(config, wc.branch, int(wc.chunk), wc.study))))),
        mem_mb=1000,
    log:
        f"{RES}/logs/sweep_chunk/{{study}}/{{branch}}_chunk{{chunk}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/sweep_chunk/{{study}}/{{branch}}_chunk{{chunk}}.tsv"
    script:
        "../scripts/sweep_chunk.py"


rule gather_sweep:
    input:
        chunks=lambda wc: [f"{RES}/sweeps/{wc.study}/{b}_chunk{c}.nc" for b in branches(config, wc.study)
                           for c in chunk_ids(config, wc.study)],
        code=code("gather_sweep"),
    output:
        f"{RES}/sweeps/{{study}}.nc",
    params:
        branches=lambda wc: branches(config, wc.study),
    log:
        f"{RES}/logs/gather_sweep/{{study}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/gather_sweep/{{study}}.tsv"
    script:
        "../scripts/gather_sweep.py"


rule sweep_overview:
    input:
        sweep=f"{RES}/sweeps/{{study}}.nc",
        code=code("sweep_overview"),
    output:
        response=report(f"{RES}/figures/sweeps/{{study}}_response.png", caption="../report/sweep_overview.rst",
                        category="Response and spectra against speed", subcategory=lambda wc: study_label(wc.study)),
        waterfall=report(f"{RES}/figures/sweeps/{{study}}_waterfall.png", caption="../report/sweep_overview.rst",
                         category="Response and spectra against speed", subcategory=lambda wc: study_label(wc.study)),
    params:
        description=lambda wc: STUDIES[wc.study]["description"],
    log:
        f"{RES}/logs/sweep_overview/{{study}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/sweep_overview/{{study}}.tsv"
    script:
        "../scripts/sweep_overview.py"


rule bifurcation_figure:
    # the figure and its regime table in one job (each is a second's work; a job's start-up is more)
    input:
        sweep=lambda wc: f"{RES}/sweeps/{figure_study(wc.fig)}.nc",
        code=code("bifurcation_figure"),
    output:
        figure=report(f"{RES}/figures/{{fig}}.png", caption="../report/bifurcation.rst", category="Bifurcation diagrams",
                      subcategory=figure_label),
        regimes=report(f"{RES}/tables/regimes_{{fig}}.csv", caption="../report/bifurcation.rst",
                       category="Bifurcation diagrams", subcategory=figure_label),
    wildcard_constraints:
        fig="|".join(FIGURES),
    params:
        spec=lambda wc: config["studies"][figure_study(wc.fig)]["figures"][wc.fig],
        description=lambda wc: config["studies"][figure_study(wc.fig)]["description"],
    log:
        f"{RES}/logs/bifurcation_figure/{{fig}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/bifurcation_figure/{{fig}}.tsv"
    script:
        "../scripts/bifurcation_figure.py"


rule regimes_vs_paper:
    input:
        sweeps=[f"{RES}/sweeps/{study}.nc" for study in config["studies"]],
        paper=str(HERE / "config" / "paper_regimes.yaml"),
        code=code("regimes_vs_paper"),
    output:
        report(f"{RES}/tables/regimes_vs_paper.md", caption="../report/regimes.rst", category="Comparison with the paper",
               subcategory="Regime sequences of Section 4"),
    params:
        studies=config["studies"],
    log:
        f"{RES}/logs/regimes_vs_paper.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/regimes_vs_paper.tsv"
    script:
        "../scripts/regimes_vs_paper.py"


rule steady_states:
    input:
        sweeps=[f"{RES}/sweeps/{study}.nc" for study in STUDIES],
        code=code("steady_states"),
    output:
        table=report(f"{RES}/tables/steady_states.csv", caption="../report/steady_states.rst", category="Steady states",
                     subcategory="All studies"),
        explanations=report(f"{RES}/tables/verdict_explanations.csv", caption="../report/steady_states.rst",
                            category="Steady states", subcategory="All studies"),
    log:
        f"{RES}/logs/steady_states.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/steady_states.tsv"
    script:
        "../scripts/steady_states.py"


for _map, _spec in (config.get("maps") or {}).items():

    rule:
        name:
            f"map_{_map}"
        input:
            sweeps=map_sweeps(_map),
            code=code("parameter_map"),
        output:
            figure=report(f"{RES}/figures/{_map}.png", caption="../report/map.rst", category="Parameter maps",
                          subcategory=_map),
            table=report(f"{RES}/tables/{_map}.csv", caption="../report/map.rst", category="Parameter maps",
                         subcategory=_map),
        params:
            spec=_spec,
            studies=[s for s in STUDIES if s.startswith(f"{_map}__")],
        log:
            f"{RES}/logs/map/{_map}.log",
        benchmark:
            f"{RES}/benchmarks/snakemake/map/{_map}.tsv"
        script:
            "../scripts/parameter_map.py"


# periodic orbits by shooting along speed (config `orbits`, each study at its own step and grid):
# not in the default target, run by `snakemake -j2 branches`; the branch and its bifurcations
# explain the sweep's period-2 bands, and where no orbit attracts (the settled state's largest
# Lyapunov exponent positive) the per-speed table says so
rule periodic_branch:
    input:
        sweep=f"{RES}/sweeps/{{study}}.nc",
        engine=ENGINE,
        code=code("periodic_branch"),
    output:
        branch=f"{RES}/orbits/{{study}}.nc",
        table=f"{RES}/tables/bifurcations_{{study}}.csv",
        states=f"{RES}/tables/orbit_states_{{study}}.csv",
    params:
        case=lambda wc: orbit_case_dict(config, wc.study, HERE),
        rpms=lambda wc: [float(r) for r in orbit_speeds(config, wc.study)],
        locate_tol=lambda wc: float(config["orbits"].get("locate_tol_rpm", 10.0)),
        method=config.get("orbits", {}).get("method", "natural"),
    log:
        f"{RES}/logs/periodic_branch/{{study}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/periodic_branch/{{study}}.tsv"
    script:
        "../scripts/periodic_branch.py"


# a study's periodic branch over its sweep (a figure only: a change of plots.py redraws it)
rule branch_figure:
    input:
        sweep=f"{RES}/sweeps/{{study}}.nc",
        branch=f"{RES}/orbits/{{study}}.nc",
        table=f"{RES}/tables/bifurcations_{{study}}.csv",
        code=code("branch_figure"),
    output:
        report(f"{RES}/figures/orbits_{{study}}.png", caption="../report/orbits.rst", category="Periodic orbits",
               subcategory=lambda wc: study_label(wc.study)),
    params:
        node=lambda wc: next(iter(STUDIES[wc.study]["figures"].values()))["node"],
        spool=lambda wc: next(iter(STUDIES[wc.study]["figures"].values()))["spool"],
    log:
        f"{RES}/logs/branch_figure/{{study}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/branch_figure/{{study}}.tsv"
    script:
        "../scripts/branch_figure.py"


# a study's bifurcation figure with its periodic branch drawn over it
rule orbits_over_bifurcation:
    input:
        sweep=lambda wc: f"{RES}/sweeps/{figure_study(wc.fig)}.nc",
        branch=lambda wc: f"{RES}/orbits/{figure_study(wc.fig)}.nc",
        table=lambda wc: f"{RES}/tables/bifurcations_{figure_study(wc.fig)}.csv",
        code=code("orbits_over_bifurcation"),
    output:
        report(f"{RES}/figures/{{fig}}_orbits.png", caption="../report/orbits.rst", category="Periodic orbits",
               subcategory=figure_label),
    wildcard_constraints:
        fig="|".join(FIGURES),
    params:
        spec=lambda wc: config["studies"][figure_study(wc.fig)]["figures"][wc.fig],
        description=lambda wc: config["studies"][figure_study(wc.fig)]["description"],
    log:
        f"{RES}/logs/orbits_over_bifurcation/{{fig}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/orbits_over_bifurcation/{{fig}}.tsv"
    script:
        "../scripts/orbits_over_bifurcation.py"


# the routes the paper names beside the located bifurcations of the branches
rule routes_vs_paper:
    input:
        sweeps=[f"{RES}/sweeps/{study}.nc" for study in ORBIT_STUDIES],
        branches=[f"{RES}/orbits/{study}.nc" for study in ORBIT_STUDIES],
        tables=[f"{RES}/tables/bifurcations_{study}.csv" for study in ORBIT_STUDIES],
        paper=str(HERE / "config" / "paper_regimes.yaml"),
        code=code("routes_vs_paper"),
    output:
        f"{RES}/tables/routes_vs_paper.csv",
    params:
        studies=config["studies"],
        orbit_studies=ORBIT_STUDIES,
    log:
        f"{RES}/logs/routes_vs_paper.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/routes_vs_paper.tsv"
    script:
        "../scripts/routes_vs_paper.py"


rule branches:
    input:
        [f"{RES}/{kind}" for study in ORBIT_STUDIES
         for kind in (f"orbits/{study}.nc", f"tables/bifurcations_{study}.csv", f"tables/orbit_states_{study}.csv",
                      f"figures/orbits_{study}.png")],
        f"{RES}/tables/routes_vs_paper.csv",
        [f"{RES}/figures/{fig}_orbits.png" for study in ORBIT_STUDIES for fig in config["studies"][study]["figures"]],
