"""How far the study's work is from the least its steady-state test allows.

    python benchmarks/work_bound.py [--results results] [--json out.json]

Reads the gathered sweeps (``<results>/sweeps/*.nc``) and prints, per verdict and per study, the
time steps integrated against ``least_steps``: the fewest steps after which the test's rules can
give each speed its verdict, whatever the motion (``rotorstudy.solver.steady_state._Plan.least_steps``,
on the run's own schedule of tests: two passing tests after the record and the least lag for a
settled speed, what a motion steady from its first step takes; for a steady_irregular one the
first test whose rules any residuals could pass, the verdict tests started by the run's own decay
and the look-back of two horizons filled; the chaos test and its record; the cap). No faster step,
shorter transient or better continuation can take the study below it without a change of the
test's rules (its record, lag, horizons or cap). Steps are the same on any machine.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np


def bound_rows(results: Path) -> tuple:
    """``(by_verdict, by_study)``: rows of speeds, steps and least steps (millions)."""
    from rotorstudy.analysis.regimes import VERDICTS
    from rotorstudy.io import read_dataset

    files = sorted((results / "sweeps").glob("*.nc"))
    if not files:
        raise SystemExit(f"{results / 'sweeps'}: no gathered sweeps (*.nc); run the study first")
    verdicts = {v: [0, 0, 0] for v in VERDICTS}
    studies = []
    for f in files:
        with read_dataset(f) as ds:
            if "least_steps" not in ds:
                raise SystemExit(f"{f}: no variable least_steps (a study from before it was recorded); run it again")
            ok = ~ds["diverged"].values.astype(bool).ravel()
            verdict = ds["verdict"].values.ravel()[ok]
            steps = ds["steps"].values.ravel()[ok].astype(np.int64)
            least = ds["least_steps"].values.ravel()[ok].astype(np.int64)
        if (least < 0).any() or (least > steps).any():
            raise SystemExit(f"{f}: least_steps outside 0..steps at {int(((least < 0) | (least > steps)).sum())} speeds "
                             "(a study from before least_steps followed the run's schedule, 9455b77: run it again)")
        for code, v in enumerate(VERDICTS):
            m = verdict == code
            verdicts[v][0] += int(m.sum())
            verdicts[v][1] += int(steps[m].sum())
            verdicts[v][2] += int(least[m].sum())
        studies.append(dict(study=f.stem, speeds=int(ok.sum()), steps_million=steps.sum() / 1e6,
                            least_million=least.sum() / 1e6))
    by_verdict = [dict(verdict=v, speeds=n, steps_million=s / 1e6, least_million=l / 1e6)
                  for v, (n, s, l) in verdicts.items() if n]
    return by_verdict, studies


def _print(rows: list, key: str) -> None:
    print(f"{key:34s} {'speeds':>6s} {'steps (M)':>10s} {'least (M)':>10s} {'least / steps':>13s}")
    for r in rows:
        print(f"{r[key]:34s} {r['speeds']:6d} {r['steps_million']:10.2f} {r['least_million']:10.2f} "
              f"{r['least_million'] / r['steps_million']:13.2f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="results", type=Path)
    ap.add_argument("--json", type=Path, help="also write the rows here")
    args = ap.parse_args(argv)
    by_verdict, studies = bound_rows(args.results)
    total = dict(verdict="all", speeds=sum(r["speeds"] for r in by_verdict),
                 steps_million=sum(r["steps_million"] for r in by_verdict),
                 least_million=sum(r["least_million"] for r in by_verdict))
    _print(by_verdict + [total], "verdict")
    print()
    _print(studies, "study")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(dict(by_verdict=by_verdict, total=total, studies=studies), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
