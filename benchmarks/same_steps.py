"""Whether two checkouts integrate alike: the same steps from the same start, state against state.

    python benchmarks/same_steps.py OTHER_CHECKOUT_OR_COMMIT [--steps 30000] [--tight 1e-13] [-o out.json]

Each checkout runs in a fresh process with its own ``src`` first on its path: three operating
points of the benchmark's case (``run.BASE``: nonlinear supports at 8400 rpm, the same with the
rub at 20100 rpm, linear supports with the rub at 20100 rpm; full model) and two of the study's
reduced model (the step's fused form: nonlinear supports at 8400 rpm, with the rub at 20100 rpm),
``--steps`` steps from
the static equilibrium, no steady-state test. The table gives the largest difference of the final
positions and velocities (accelerations in the JSON) and whether the states are equal to the bit, and each run's
Newton work. Two checkouts whose steps agree to the bit differ in a study only by where its
steady-state test stops each speed (and what the next speed starts from): behaviour outside the
verdict unchanged.

Where they do not agree to the bit (a change of the Newton solve: another predictor, another
stopping point within the tolerance), the measure is the Newton tolerance's own effect: the other
checkout is run again with the link solve's tolerance tightened to ``--tight`` (m), and the table
gives both checkouts' distance from that run beside each other. A change whose distance is of the
order of the other's moves the state within what the tolerance allows.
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

from run import cpu_model, exported_checkout, write_json  # noqa: E402

CHILD = r"""
import sys, json
sys.path.insert(0, sys.argv[1] + "/src"); sys.path.insert(0, sys.argv[1] + "/benchmarks")
import numpy as np
from run import BASE
from rotorstudy.solver import advance, build_system, case_from_dict, start_state
steps, out = int(sys.argv[2]), sys.argv[3]
tol = float(sys.argv[4]) if len(sys.argv) > 4 else None
rub = dict(enabled=True, k_c=1e9)
reduced = dict(max_frequency=10000.0)  # the study's model (config/config.yaml), the step's fused form
cases = {"nonlinear supports, 8400 rpm": (dict(BASE), 8400.0),
         "nonlinear supports and rub, 20100 rpm": (dict(BASE, rub=rub), 20100.0),
         "linear supports and rub, 20100 rpm": (dict(BASE, supports=dict(variant="linear", sfds=[]), rub=rub), 20100.0),
         "reduced, nonlinear supports, 8400 rpm": (dict(BASE, reduction=reduced), 8400.0),
         "reduced, nonlinear supports and rub, 20100 rpm": (dict(BASE, rub=rub, reduction=reduced), 20100.0)}
states, work = {}, {}
for name, (doc, rpm) in cases.items():
    s = build_system(case_from_dict(doc), rpm)
    st = start_state(s)
    run = advance(s, st, steps, newton_tol=tol)
    states[name] = np.concatenate([st.q, st.v, st.a]).tolist()
    work[name] = {k: int(v) for k, v in run.work.items()}
json.dump(dict(states=states, work=work), open(out, "w"))
"""


def one_run(checkout: Path, steps: int, newton_tol: float | None = None) -> dict:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH="")
    env.pop("NUMBA_CACHE_DIR", None)  # each checkout its own cache, keyed on its kernels' sources
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "states.json"
        tol = [] if newton_tol is None else [repr(float(newton_tol))]
        subprocess.run([sys.executable, "-c", CHILD, str(checkout), str(steps), str(out)] + tol, env=env,
                       capture_output=True, text=True, check=True, cwd=str(checkout))
        return json.loads(out.read_text())


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", help="another checkout (a folder) or a commit of this repository")
    ap.add_argument("--steps", type=int, default=30000)
    ap.add_argument("--tight", type=float, default=1e-13,
                    help="the Newton tolerance (m) of the other checkout's reference run")
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        return _compare(args, exported_checkout(args.other, Path(tmp)))


def _compare(args, checkout: Path) -> dict:
    """Both checkouts' runs (``checkout``: the other, exported if a commit) and the table."""
    this, other = one_run(ROOT, args.steps), one_run(checkout, args.steps)
    tight = one_run(checkout, args.steps, args.tight)
    rows = []
    print(f"{args.steps} steps from the static equilibrium, this checkout against {args.other} ({cpu_model()})")
    print(f"max |difference| of the final positions (m) and velocities (m/s); 'ref': the other checkout at "
          f"Newton tolerance {args.tight:g} m")
    print(f"{'operating point':<48} {'quantity':<9} {'this-other':>10} {'this-ref':>9} {'other-ref':>9} {'largest':>9} "
          f"{'to the bit':>10}  work alike")
    for name in this["states"]:
        a, b, c = (np.asarray(x["states"][name]) for x in (this, other, tight))
        n = a.size // 3
        row = dict(case=name, bitwise=bool(np.array_equal(a, b)), same_work=this["work"][name] == other["work"][name],
                   work=this["work"][name], other_work=other["work"][name])
        for k, quantity in enumerate(("position", "velocity", "acceleration")):
            part = slice(k * n, (k + 1) * n)
            row[quantity] = dict(this_other=float(np.max(np.abs(a[part] - b[part]))),
                                 this_reference=float(np.max(np.abs(a[part] - c[part]))),
                                 other_reference=float(np.max(np.abs(b[part] - c[part]))),
                                 largest=float(np.max(np.abs(a[part]))))
        rows.append(row)
        for quantity in ("position", "velocity"):
            d = row[quantity]
            print(f"{name if quantity == 'position' else '':<48} {quantity:<9} {d['this_other']:>10.3g} "
                  f"{d['this_reference']:>9.3g} {d['other_reference']:>9.3g} {d['largest']:>9.3g} "
                  f"{str(row['bitwise']):>10}  {row['same_work']}")
    result = dict(cpu_model=cpu_model(), steps=args.steps, tight_newton_tol=args.tight, this=str(ROOT),
                  other=str(args.other), rows=rows)
    if args.output:
        write_json(result, args.output)
    return result


if __name__ == "__main__":
    main()
