"""Whether two checkouts integrate alike: the same steps from the same start, state against state.

    python benchmarks/same_steps.py OTHER_CHECKOUT [--steps 30000] [-o out.json]

Each checkout runs in a fresh process with its own ``src`` first on its path: three operating
points of the benchmark's case (``run.BASE``: nonlinear supports at 8400 rpm, the same with the
rub at 20100 rpm, linear supports with the rub at 20100 rpm; full model), ``--steps`` steps from
the static equilibrium, no steady-state test. The table gives the largest difference of the final
positions, velocities and accelerations and whether they are equal to the bit, and each run's
Newton work. Two checkouts whose steps agree to the bit differ in a study only by where its
steady-state test stops each speed (and what the next speed starts from): behaviour outside the
verdict unchanged.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from run import cpu_model, write_json  # noqa: E402

CHILD = r"""
import sys, json
sys.path.insert(0, sys.argv[1] + "/src"); sys.path.insert(0, sys.argv[1] + "/benchmarks")
import numpy as np
from run import BASE
from rotorstudy.solver import advance, build_system, case_from_dict, start_state
steps, out = int(sys.argv[2]), sys.argv[3]
rub = dict(enabled=True, k_c=1e9)
cases = {"nonlinear supports, 8400 rpm": (dict(BASE), 8400.0),
         "nonlinear supports and rub, 20100 rpm": (dict(BASE, rub=rub), 20100.0),
         "linear supports and rub, 20100 rpm": (dict(BASE, supports=dict(variant="linear", sfds=[]), rub=rub), 20100.0)}
states, work = {}, {}
for name, (doc, rpm) in cases.items():
    s = build_system(case_from_dict(doc), rpm)
    st = start_state(s)
    run = advance(s, st, steps)
    states[name] = np.concatenate([st.q, st.v, st.a]).tolist()
    work[name] = {k: int(v) for k, v in run.work.items()}
json.dump(dict(states=states, work=work), open(out, "w"))
"""


def one_run(checkout: Path, steps: int) -> dict:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH="")
    env.pop("NUMBA_CACHE_DIR", None)  # each checkout its own cache, keyed on its kernels' sources
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "states.json"
        subprocess.run([sys.executable, "-c", CHILD, str(checkout), str(steps), str(out)], env=env,
                       capture_output=True, text=True, check=True, cwd=str(checkout))
        return json.loads(out.read_text())


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path)
    ap.add_argument("--steps", type=int, default=30000)
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args(argv)
    this, other = one_run(ROOT, args.steps), one_run(args.other, args.steps)
    rows = []
    print(f"{args.steps} steps from the static equilibrium, this checkout against {args.other} ({cpu_model()})")
    print(f"{'operating point':<40} {'max |difference|':>17} {'largest value':>14} {'to the bit':>11}  work alike")
    for name, a in this["states"].items():
        a, b = np.asarray(a), np.asarray(other["states"][name])
        row = dict(case=name, max_difference=float(np.max(np.abs(a - b))), largest=float(np.max(np.abs(a))),
                   bitwise=bool(np.array_equal(a, b)), same_work=this["work"][name] == other["work"][name],
                   work=this["work"][name])
        rows.append(row)
        print(f"{name:<40} {row['max_difference']:>17.3g} {row['largest']:>14.3g} {str(row['bitwise']):>11}  "
              f"{row['same_work']}")
    result = dict(cpu_model=cpu_model(), steps=args.steps, this=str(ROOT), other=str(args.other.resolve()), rows=rows)
    if args.output:
        write_json(result, args.output)
    return result


if __name__ == "__main__":
    main()
