"""The steady step of two checkouts side by side: paired runs, alternating, on this machine.

    python benchmarks/paired_step.py OTHER_CHECKOUT_OR_COMMIT [--rpm 8400] [--pairs 5] [--steps 20000] [-o out.json]

Each run is a fresh process with one checkout's ``src`` first on its path (and its own Numba
cache): the benchmark's case (``run.BASE``: nonlinear supports, Group 1) on the reduced model at
``--rpm``, 20000 steps to settle, then the median of 5 timed calls of ``--steps`` steps. The
runs alternate (this, other, this, other, ...) so that the VM's drift, up to 40 % between runs
here, falls on both alike; the table gives each pair's ratio and the median of the ratios.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from run import cpu_model, exported_checkout, write_json  # noqa: E402

CHILD = r"""
import sys, time, json
sys.path.insert(0, sys.argv[1] + "/src"); sys.path.insert(0, sys.argv[1] + "/benchmarks")
import numpy as np
from run import BASE
from rotorstudy.solver import advance, build_system, case_from_dict, start_state
rpm, steps = float(sys.argv[2]), int(sys.argv[3])
s = build_system(case_from_dict(dict(BASE, reduction={"max_frequency": 10000.0})), rpm)
st = start_state(s)
advance(s, st, 20000)
times = []
for _ in range(5):
    t0 = time.perf_counter()
    advance(s, st, steps)
    times.append(time.perf_counter() - t0)
print(json.dumps({"us_per_step": 1e6 * float(np.median(times)) / steps}))
"""


def one_run(checkout: Path, rpm: float, steps: int) -> float:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH="")
    env.pop("NUMBA_CACHE_DIR", None)  # each checkout its own cache, keyed on its kernels' sources
    out = subprocess.run([sys.executable, "-c", CHILD, str(checkout), str(rpm), str(steps)], env=env,
                         capture_output=True, text=True, check=True, cwd=str(checkout))
    return json.loads(out.stdout.strip().splitlines()[-1])["us_per_step"]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", help="another checkout (a folder) or a commit of this repository")
    ap.add_argument("--rpm", type=float, default=8400.0)
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        return _compare(args, exported_checkout(args.other, Path(tmp)))


def _compare(args, checkout: Path) -> dict:
    """The paired runs of this checkout and ``checkout`` (the other, exported if a commit)."""
    for path in (ROOT, checkout):  # compile each one's kernels first, untimed
        one_run(path, args.rpm, 100)
    rows = []
    for k in range(args.pairs):
        this, other = one_run(ROOT, args.rpm, args.steps), one_run(checkout, args.rpm, args.steps)
        rows.append(dict(pair=k, this_us=this, other_us=other, ratio=this / other))
    ratio = float(np.median([r["ratio"] for r in rows]))
    print(f"steady step, reduced model, {args.rpm:g} rpm, {cpu_model()} (us per step, median of 5 calls a run)")
    print(f"{'pair':>4} {'this':>8} {'other':>8} {'ratio':>7}")
    for r in rows:
        print(f"{r['pair']:>4} {r['this_us']:8.3f} {r['other_us']:8.3f} {r['ratio']:7.3f}")
    print(f"median ratio this / other: {ratio:.3f}")
    result = dict(cpu_model=cpu_model(), rpm=args.rpm, this=str(ROOT), other=str(args.other), pairs=rows,
                  median_ratio=ratio)
    if args.output:
        write_json(result, args.output)
    return result


if __name__ == "__main__":
    main()
