"""Write workflow/expected_seconds.csv from the benchmark files of a finished study.

    python benchmarks/expected_work.py [RESULTS] [-o workflow/expected_seconds.csv]

RESULTS defaults to ``results``. Each job's wall seconds (the ``s`` column of
``RESULTS/benchmarks/snakemake/<rule>/.../<job>.tsv``; the median if a job ran several times)
become a row ``job,seconds`` with ``job`` the file's path under ``benchmarks/snakemake`` without
``.tsv``. The workflow orders ready jobs by them (workflow/rules/common.smk, ``priority``): only
their ratios matter, so a table from one machine serves another.
"""
from __future__ import annotations

import argparse
import csv
import platform
import statistics
import subprocess
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def job_seconds(results: Path) -> dict:
    base = results / "benchmarks" / "snakemake"
    out = {}
    for tsv in sorted(base.rglob("*.tsv")):
        with open(tsv, newline="") as f:
            rows = list(csv.DictReader(f, delimiter="\t"))
        if rows:
            out[str(tsv.relative_to(base).with_suffix(""))] = statistics.median(float(r["s"]) for r in rows)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="?", default="results", help="a finished study's results directory")
    ap.add_argument("-o", "--output", default=str(ROOT / "workflow" / "expected_seconds.csv"), help="the table to write")
    args = ap.parse_args(argv)
    seconds = job_seconds(Path(args.results))
    if not seconds:
        raise SystemExit(f"{args.results}/benchmarks/snakemake: no benchmark files; run the study first")
    from rotorstudy.io import write_csv

    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    write_csv(args.output, [{"job": job, "seconds": f"{s:.2f}"} for job, s in sorted(seconds.items())], ["job", "seconds"],
              [f"wall seconds per job of the study in {args.results} (written at commit {rev or 'unknown'}, "
               f"{platform.processor() or platform.machine()}, {date.today()}); benchmarks/expected_work.py"])
    print(f"wrote {args.output}: {len(seconds)} jobs, {sum(seconds.values()):.0f} s in all")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
