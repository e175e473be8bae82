# Section 4.1.1: varying-compliance vibration at 900/600 rpm (Figs 8 and 9).
rule vc_run:
    input:
        engine=ENGINE,
        code=code("vc_run"),
    output:
        f"{RES}/vc/vc.nc",
    priority: int(round(expected_seconds("vc_run", 10)))
    params:
        case=lambda wc: case_dict(config, config["vc"], HERE),
        rpm=config["vc"]["rpm"],
    log:
        f"{RES}/logs/vc_run.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/vc_run.tsv"
    script:
        "../scripts/vc_run.py"


rule vc_figure:
    input:
        result=f"{RES}/vc/vc.nc",
        code=code("vc_figure"),
    output:
        report(f"{RES}/figures/{{fig}}.png", caption="../report/vc.rst", category="VC vibration",
               subcategory=lambda wc: f"{wc.fig}: {config['vc']['figures'][wc.fig]['rotor']}"),
    wildcard_constraints:
        fig="fig08|fig09",
    params:
        spec=lambda wc: config["vc"]["figures"][wc.fig],
        rpm=config["vc"]["rpm"],
    log:
        f"{RES}/logs/vc_figure/{{fig}}.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/vc_figure/{{fig}}.tsv"
    script:
        "../scripts/vc_figure.py"
