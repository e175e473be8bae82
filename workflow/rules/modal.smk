# Section 3: the linear model (Table 3, Fig. 7) and its Campbell diagram.
rule table3:
    input:
        engine=ENGINE,
        code=code("table3"),
    output:
        table=report(f"{RES}/tables/table3.csv", caption="../report/table3.rst", category="Linear model",
                     subcategory="Table 3 and mode shapes"),
        modes=report(f"{RES}/figures/fig07_modes.png", caption="../report/fig07.rst", category="Linear model",
                     subcategory="Table 3 and mode shapes"),
    log:
        f"{RES}/logs/table3.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/table3.tsv"
    script:
        "../scripts/table3.py"


rule campbell:
    input:
        engine=ENGINE,
        code=code("campbell"),
    output:
        figure=report(f"{RES}/figures/campbell.png", caption="../report/campbell.rst", category="Linear model",
                      subcategory="Campbell diagram"),
        critical=report(f"{RES}/tables/campbell_crossings.csv", caption="../report/campbell.rst",
                        category="Linear model", subcategory="Campbell diagram"),
    params:
        rpm_max=config["sweep"]["rpm_stop"],
        speed_ratio=config["defaults"].get("speed_ratio"),
    log:
        f"{RES}/logs/campbell.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/campbell.tsv"
    script:
        "../scripts/campbell.py"


rule engine_geometry:
    input:
        engine=ENGINE,
        code=code("engine_geometry"),
    output:
        report(f"{RES}/figures/engine_geometry.png", caption="../report/geometry.rst", category="Linear model",
               subcategory="The engine drawn to scale"),
    log:
        f"{RES}/logs/engine_geometry.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/engine_geometry.tsv"
    script:
        "../scripts/engine_geometry.py"


rule critical_speeds:
    input:
        engine=ENGINE,
        sweeps=[f"{RES}/sweeps/{s}.nc" for s in CRITICAL_STUDIES],
        campbell=f"{RES}/tables/campbell_crossings.csv",
        code=code("critical_speeds"),
    output:
        table=report(f"{RES}/tables/critical_speeds.csv", caption="../report/critical_speeds.rst",
                     category="Linear model", subcategory="Critical speeds and their modes"),
        energy=report(f"{RES}/tables/modal_energy.csv", caption="../report/critical_modes.rst",
                      category="Linear model", subcategory="Critical speeds and their modes"),
        figure=report(f"{RES}/figures/critical_modes.png", caption="../report/critical_modes.rst",
                      category="Linear model", subcategory="Critical speeds and their modes"),
    params:
        nodes=CRITICAL_NODES,
        studies=CRITICAL_STUDIES,
        figures=CRITICAL_FIGURE_SPECS,
    log:
        f"{RES}/logs/critical_speeds.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/critical_speeds.tsv"
    script:
        "../scripts/critical_speeds.py"
