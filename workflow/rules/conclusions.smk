# The paper's conclusions (Sec 5) and Section 4's quantitative claims, each a criterion on this
# study's results (rotorstudy.conclusions; claims and thresholds in the config's claims file).
CONCLUSION_STUDIES = sorted(set(config["conclusions"]["roles"].values()))
CONCLUSION_TABLES = [t["table"] for t in config.get("sfd", {"targets": {}})["targets"].values()]
# each figure of those studies, with its study
CONCLUSION_FIGURES = {fig: dict(spec, study=name) for name, st in config["studies"].items()
                      for fig, spec in st["figures"].items() if name in CONCLUSION_STUDIES}


rule conclusions:
    input:
        sweeps=[f"{RES}/sweeps/{study}.nc" for study in CONCLUSION_STUDIES],
        sfd_tables=[f"{RES}/tables/{t}.csv" for t in CONCLUSION_TABLES],
        critical=[f"{RES}/tables/critical_speeds.csv"] if CRITICAL_STUDIES else [],
        claims=str(HERE / config["conclusions"]["claims"]),
        paper=str(HERE / "config" / "paper_regimes.yaml"),
        code=code("conclusions"),
    output:
        table=report(f"{RES}/tables/conclusions.csv", caption="../report/conclusions.rst", category="Conclusions",
                     subcategory="The claims file's claims"),
        markdown=report(f"{RES}/tables/conclusions.md", caption="../report/conclusions.rst", category="Conclusions",
                        subcategory="The claims file's claims"),
    params:
        studies=CONCLUSION_STUDIES,
        tables=CONCLUSION_TABLES,
        roles=config["conclusions"]["roles"],
        figures=CONCLUSION_FIGURES,
        title="The paper's conclusions measured on this study",
    log:
        f"{RES}/logs/conclusions.log",
    benchmark:
        f"{RES}/benchmarks/snakemake/conclusions.tsv"
    script:
        "../scripts/conclusions.py"
