# Step convergence (`snakemake -j2 convergence`, not in the default target): a sample of every
# study's speeds (config `convergence.every`, default every 8th of its first branch) rerun at
# `convergence.factor` (default 4) times the steps per revolution from the state each started from
# in the study; then the table of what agrees and each figure with the speeds that changed marked.
CONV = f"{RES}/convergence"
CONVERGENCE = config.get("convergence") or {}


rule convergence_runs:
    input:
        sweep=f"{RES}/sweeps/{{study}}.nc",
        code=code("convergence_runs"),
    output:
        f"{CONV}/{{study}}.nc",
    wildcard_constraints:
        study="|".join(STUDIES),
    params:
        case=lambda wc: case_dict(config, STUDIES[wc.study], HERE),
        options=CONVERGENCE,
        classification=lambda wc: sweep_settings(config, wc.study).get("classification", {}),
    log:
        f"{RES}/logs/convergence_runs/{{study}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/convergence_runs/{{study}}.tsv"
    script:
        "../scripts/convergence_runs.py"


rule convergence_table:
    input:
        coarse=[f"{RES}/sweeps/{study}.nc" for study in STUDIES],
        fine=[f"{CONV}/{study}.nc" for study in STUDIES],
        code=code("convergence_table"),
    output:
        table=report(f"{RES}/tables/step_convergence.csv", caption="../report/convergence.rst", category="Step convergence",
                     subcategory="All studies"),
        markdown=report(f"{RES}/tables/step_convergence.md", caption="../report/convergence.rst",
                        category="Step convergence", subcategory="All studies"),
    params:
        studies=list(STUDIES),
    log:
        f"{RES}/logs/convergence_table.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/convergence_table.tsv"
    script:
        "../scripts/convergence_table.py"


rule convergence_figure:
    input:
        sweep=lambda wc: f"{RES}/sweeps/{figure_study(wc.fig)}.nc",
        table=f"{RES}/tables/step_convergence.csv",
        code=code("convergence_figure"),
    output:
        report(f"{RES}/figures/convergence/{{fig}}.png", caption="../report/convergence.rst", category="Step convergence",
               subcategory=figure_label),
    wildcard_constraints:
        fig="|".join(FIGURES),
    params:
        spec=lambda wc: config["studies"][figure_study(wc.fig)]["figures"][wc.fig],
        description=lambda wc: config["studies"][figure_study(wc.fig)]["description"],
        study=lambda wc: figure_study(wc.fig),
    log:
        f"{RES}/logs/convergence_figure/{{fig}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/convergence_figure/{{fig}}.tsv"
    script:
        "../scripts/convergence_figure.py"


rule convergence:
    input:
        rules.convergence_table.output,
        [f"{RES}/figures/convergence/{fig}.png" for fig in FIGURES],
