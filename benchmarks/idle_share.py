"""How well a finished `snakemake -jN` run used its cores, from its Snakemake log.

    python benchmarks/idle_share.py [LOG] [--cores 2] [--json out.json]

LOG defaults to the newest ``.snakemake/log/*.snakemake.log`` of the working directory. Every
job is taken to hold one core from its start line to its ``Finished jobid`` line. Prints the
wall time, the busy core-seconds, the idle share ``1 - busy / (cores x wall)``, the time during
which fewer than ``cores`` jobs ran and the longest stretch one job ran alone, and writes them as
JSON.
"""
from __future__ import annotations

import argparse
import json
import re
from datetime import datetime
from pathlib import Path

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")


def job_intervals(text: str) -> dict:
    """``{jobid: [start, end]}`` in seconds from the log's first time stamp: a job starts at the
    stamp above its ``rule``/``localrule`` block and ends at the stamp above ``Finished jobid``."""
    t = t0 = None
    jobs: dict = {}
    starting = False
    for line in text.splitlines():
        s = line.strip()
        m = STAMP.match(s)
        if m:
            t = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y").timestamp()
            t0 = t if t0 is None else t0
        elif s.startswith(("rule ", "localrule ")) and s.endswith(":"):
            starting = True
        elif starting and s.startswith("jobid:"):
            jobs[int(s.split(":")[1])] = [t - t0, None]
            starting = False
        elif s.startswith("Finished jobid:") and int(s.split(":")[1].split()[0]) in jobs:
            jobs[int(s.split(":")[1].split()[0])][1] = t - t0
    return {j: iv for j, iv in jobs.items() if iv[1] is not None}


def core_use(jobs: dict, cores: int) -> dict:
    if not jobs:
        raise SystemExit("no finished jobs in the log")
    wall = max(e for _, e in jobs.values()) - min(s for s, _ in jobs.values())
    busy = sum(e - s for s, e in jobs.values())
    events = sorted([(s, 1) for s, _ in jobs.values()] + [(e, -1) for _, e in jobs.values()])
    running, t_prev, underused, lone = 0, events[0][0], 0.0, []
    for t, d in events:
        if running < cores:
            underused += t - t_prev
        if running == 1 and t > t_prev:
            lone.append(t - t_prev)
        running += d
        t_prev = t
    return {"jobs": len(jobs), "cores": cores, "wall_s": wall, "busy_core_s": busy,
            "idle_share": 1.0 - busy / (cores * wall) if wall > 0 else 0.0, "underused_s": underused,
            "longest_lone_job_s": max(lone, default=0.0)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", nargs="?", help="a Snakemake log (default: the newest in .snakemake/log)")
    ap.add_argument("--cores", type=int, default=2, help="the -j the run had")
    ap.add_argument("--json", help="write the numbers here as JSON")
    args = ap.parse_args(argv)
    log = Path(args.log) if args.log else max(Path(".snakemake/log").glob("*.snakemake.log"),
                                              key=lambda p: p.stat().st_mtime)
    use = core_use(job_intervals(log.read_text()), args.cores)
    use["log"] = str(log)
    for k in ("jobs", "wall_s", "busy_core_s", "idle_share", "underused_s", "longest_lone_job_s"):
        v = use[k]
        print(f"{k:>12}  {v:.3f}" if isinstance(v, float) else f"{k:>12}  {v}")
    if args.json:
        Path(args.json).write_text(json.dumps(use, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
