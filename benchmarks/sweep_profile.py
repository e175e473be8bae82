"""Where a sweep chunk's time goes outside the step kernel, on this machine.

    python benchmarks/sweep_profile.py [--study norub_g1_c1um] [--chunk 1] [--speeds 0:30] [--json out.json]

Runs the speeds ``--speeds`` (a slice of the chunk's speed list) of one chunk of a study of the
paper's config, continued from the static equilibrium at the first of them, under ``cProfile``,
after a short warm-up (the kernels compiled and loaded). Splits the wall time into the step
kernel (``generalized_alpha_run``), the steady-state test loop (``run_operating_point`` less the
kernel), each speed's regime indicators and record (``_ChunkResults.store``), its decay time,
building its system, and the rest (the chunk's case and engine, its dataset). The profiler's own
overhead falls on the Python parts, so their shares are upper bounds. Prints a table, writes JSON.
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from run import cpu_model, write_json  # noqa: E402

#: the parts of a chunk's time: (label, function's file suffix, function name, which time)
PARTS = [
    ("step kernel", "solver/generalized_alpha.py", "generalized_alpha_run", "tottime"),
    ("regime indicators and record", "study/sweep.py", "store", "cumtime"),
    ("decay time", "solver/linearised.py", "decay_time", "cumtime"),
    ("system at the speed", "solver/system.py", "build_system", "cumtime"),
]


def _times(stats: pstats.Stats, suffix: str, name: str, which: str) -> float:
    total = 0.0
    for (path, _, func), (_, _, tottime, cumtime, _) in stats.stats.items():
        if func == name and path.replace("\\", "/").endswith(suffix):
            total += tottime if which == "tottime" else cumtime
    return total


def profile_chunk(study: str, chunk: int, first: int, stop: int) -> dict:
    from rotorstudy.study.config import all_studies, case_dict, chunk_speeds
    from rotorstudy.study.sweep import sweep_chunk
    from rotorstudy.yamlio import load_yaml

    cfg = load_yaml((ROOT / "config" / "config.yaml").read_bytes())
    doc = case_dict(cfg, all_studies(cfg)[study], ROOT)
    rpms = [float(r) for r in chunk_speeds(cfg, "up", chunk, study)][first:stop]
    sweep_chunk(doc, rpms[:1], 20.0, study)  # warm-up: kernels compiled and loaded
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    ds = sweep_chunk(doc, rpms, 1200.0, study)
    prof.disable()
    wall = time.perf_counter() - t0
    stats = pstats.Stats(prof)
    parts = {label: _times(stats, suffix, name, which) for label, suffix, name, which in PARTS}
    loop = _times(stats, "solver/operating_point.py", "run_operating_point", "cumtime") - parts["step kernel"]
    parts = {"step kernel": parts["step kernel"], "steady-state test loop": loop,
             **{k: v for k, v in parts.items() if k != "step kernel"}}
    parts["the rest (case, engine, dataset)"] = wall - sum(parts.values())
    steps = int(ds["steps"].sum())
    return dict(study=study, chunk=chunk, rpm=[rpms[0], rpms[-1]], speeds=len(rpms), steps=steps, wall_s=wall,
                us_per_step_all_in=wall / steps * 1e6, parts_s=parts,
                shares_percent={k: 100.0 * v / wall for k, v in parts.items()})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="norub_g1_c1um", help="a study of config/config.yaml")
    ap.add_argument("--chunk", type=int, default=1, help="its chunk (up branch)")
    ap.add_argument("--speeds", default="0:30", help="the slice of the chunk's speeds, first:stop")
    ap.add_argument("--json", default=str(ROOT / "results" / "benchmarks" / "sweep_profile.json"), help="JSON output")
    args = ap.parse_args()
    first, stop = (int(x) for x in args.speeds.split(":"))
    res = profile_chunk(args.study, args.chunk, first, stop)
    res["cpu"] = cpu_model()
    print(f"{res['study']} chunk {res['chunk']}, {res['speeds']} speeds {res['rpm'][0]:g}-{res['rpm'][1]:g} rpm, "
          f"{res['steps']} steps: {res['wall_s']:.2f} s, {res['us_per_step_all_in']:.2f} us a step all in ({res['cpu']})")
    print(f"{'part':34s} {'s':>8s} {'share':>7s}")
    for k, v in res["parts_s"].items():
        print(f"{k:34s} {v:8.2f} {res['shares_percent'][k]:6.1f}%")
    write_json(res, args.json)


if __name__ == "__main__":
    main()
