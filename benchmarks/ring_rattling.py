"""What the outer rings do on the nonlinear supports (issue on periodic orbits): the largest
Lyapunov exponent of the full state against the step, and the ring-to-housing motion.

    python benchmarks/ring_rattling.py [--steps 256 1024 4096] [--cases study:rpm ...] [--json out.json]

At speeds of Fig 10a (norub_g1_c1um) and Fig 16a (nlrub_r15_c1um) of the paper's config, for
each steps-per-revolution: the steady state from the static equilibrium (the study's settling
test), then the largest Lyapunov exponent by the exact tangent of the step over 64 revolutions
in 8 windows (1/s, with its standard error), and of the SFD journals' motion relative to their
housings the share of its power at the forcing's harmonics (orders of the forcing period) and
its peak-to-peak. Physical if the exponent stays positive and the rattling converges as the
step shrinks; numerical if they shrink with the step.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = [("norub_g1_c1um", 9000.0), ("norub_g1_c1um", 14400.0), ("norub_g1_c1um", 20100.0), ("nlrub_r15_c1um", 21000.0)]


def one(study, rpm, steps):
    from rotorstudy.analysis.signals import off_harmonic_line
    from rotorstudy.solver import build_system, case_from_dict, run_operating_point
    from rotorstudy.solver.lyapunov import largest_lyapunov_exponent
    from rotorstudy.solver.stepping import advance
    from rotorstudy.study.config import all_studies, case_dict
    from rotorstudy.yamlio import load_yaml

    cfg = load_yaml((ROOT / "config" / "config.yaml").read_bytes())
    doc = case_dict(cfg, all_studies(cfg)[study], ROOT)
    doc.setdefault("integration", {})["steps_per_revolution"] = int(steps)
    doc["integration"]["max_time_step"] = 1.0  # the step this run asks for, not the case's cap
    system = build_system(case_from_dict(doc, study), rpm)
    t0 = time.perf_counter()
    rec, state = run_operating_point(system)
    lyap = largest_lyapunov_exponent(system, state, revolutions=64, windows=8)
    # the SFD journals relative to their housings over 32 forcing periods
    e = system.engine
    dofs = [(node, d) for f in e.sfds for node in (f.ring, f.housing) for d in ("x",)]
    t_f = system.forcing_period() or 1.0
    n_rec = int(round(32 * t_f * system.steps_per_revolution))
    run = advance(system, state, n_rec, dofs)
    rel = run.rec_q[:, 0::2] - run.rec_q[:, 1::2]
    period_s = t_f * 2 * np.pi / system.reference_omega
    shares = [1.0 - off_harmonic_line(rel[:, k], system.dt, period_s).share for k in range(rel.shape[1])]
    return dict(study=study, rpm=rpm, steps_per_revolution=int(system.steps_per_revolution), verdict=rec.settling.verdict,
                transient_revolutions=rec.settling.transient_revolutions,
                lyapunov_per_s=lyap.exponent, lyapunov_standard_error=lyap.standard_error,
                lyapunov_windows=[float(w) for w in lyap.window_exponents],
                lyapunov_per_forcing_period=lyap.exponent * period_s,
                sfd_names=[f.name for f in e.sfds], sfd_relative_pp_um=[float(np.ptp(rel[:, k]) * 1e6) for k in range(rel.shape[1])],
                sfd_harmonic_power_share=shares, wall_s=time.perf_counter() - t0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, nargs="+", default=[256, 1024, 4096], help="steps per revolution to compare")
    ap.add_argument("--json", default=str(ROOT / "results" / "benchmarks" / "ring_rattling.json"), help="JSON output")
    ap.add_argument("--cases", nargs="+", metavar="STUDY:RPM",
                    default=[f"{study}:{rpm:.0f}" for study, rpm in CASES], help="the cases to run (default: all four)")
    args = ap.parse_args(argv)
    cases = []
    for item in args.cases:
        study, _, rpm = item.partition(":")
        if not rpm:
            ap.error(f"--cases {item!r}: expected STUDY:RPM, e.g. norub_g1_c1um:14400")
        cases.append((study, float(rpm)))
    rows = []
    print(f"{'study':<16} {'rpm':>7} {'steps':>5} {'verdict':<16} {'lambda 1/s':>11} {'+-':>8} {'per T_f':>8} "
          f"{'SFD rel pp um (min-max)':>24} {'harmonic share (min)':>21}")
    for study, rpm in cases:
        for steps in args.steps:
            r = one(study, rpm, steps)
            rows.append(r)
            pp = r["sfd_relative_pp_um"]
            print(f"{study:<16} {rpm:>7.0f} {steps:>5d} {r['verdict']:<16} {r['lyapunov_per_s']:>11.1f} "
                  f"{r['lyapunov_standard_error']:>8.1f} {r['lyapunov_per_forcing_period']:>8.2f} "
                  f"{min(pp):>11.3f}-{max(pp):<11.3f} {min(r['sfd_harmonic_power_share']):>21.4f}", flush=True)
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from run import cpu_model

    out.write_text(json.dumps(dict(cpu=cpu_model(), rows=rows), indent=2))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
