# Section 3: the linear model (Table 3, Fig. 7) and its Campbell diagram.
rule table3:
    input:
        engine=ENGINE,
        code=CODE,
    output:
        table=f"{RES}/tables/table3.csv",
        modes=report(f"{RES}/figures/fig07_modes.png", caption="../report/fig07.rst", category="Linear model"),
    log:
        f"{RES}/logs/table3.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/table3.tsv"
    script:
        "../scripts/table3.py"


rule campbell:
    input:
        engine=ENGINE,
        code=CODE,
    output:
        figure=report(f"{RES}/figures/campbell.png", caption="../report/campbell.rst", category="Linear model"),
        critical=f"{RES}/tables/critical_speeds.csv",
    params:
        rpm_max=config["sweep"]["rpm_stop"],
        speed_ratio=config["defaults"].get("speed_ratio"),
    log:
        f"{RES}/logs/campbell.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/campbell.tsv"
    script:
        "../scripts/campbell.py"
