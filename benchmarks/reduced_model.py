"""The reduced model against the full one on the paper's studies: accuracy and speed, side by side.

    python benchmarks/reduced_model.py                       # every study of config/config.yaml
    python benchmarks/reduced_model.py --studies linrub_kc_high --rpms 12000,24000

For each study the same short sweep (continued speed to speed, each settled) runs on the full
model and on the study's reduced one (its ``reduction`` key; ``--max-frequency`` overrides it);
printed per speed: the peak-to-peak error at every recorded node and direction, both regime labels
and both settled flags; per study: wall times and integrator steps. Writes
results/benchmarks/reduced_model.json.
"""
from __future__ import annotations

import argparse
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):  # before numpy is imported
    os.environ.setdefault(_var, "1")
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from rotorstudy import __version__  # noqa: E402
from rotorstudy.analysis.regimes import REGIMES  # noqa: E402
from rotorstudy.study.config import all_studies, case_dict  # noqa: E402
from rotorstudy.study.sweep import sweep_chunk  # noqa: E402
from rotorstudy.yamlio import load_yaml  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from run import REDUCTION, cpu_model, write_json  # noqa: E402

RPMS = [9000.0, 15000.0, 21000.0, 27000.0, 33000.0, 39000.0]


def compare(config: dict, study: str, rpms, max_frequency=None) -> dict:
    """Full and reduced sweeps of one study over ``rpms``: errors, regimes, times, steps."""
    block = all_studies(config)[study]
    doc = case_dict(config, block, ROOT)
    reduction = dict(doc.get("reduction") or REDUCTION)
    if max_frequency is not None:
        reduction["max_frequency"] = max_frequency
    first = float(config["sweep"]["first_max_transient_revolutions"])
    out = {}
    for label, red in (("full", None), ("reduced", reduction)):
        d = dict(doc, reduction=red)
        t0 = time.perf_counter()
        ds = sweep_chunk(d, rpms, first, f"{study}/{label}", classification=config["sweep"]["classification"])
        out[label] = dict(wall_s=time.perf_counter() - t0, steps=int(ds["steps"].sum()),
                          peak_to_peak=ds["peak_to_peak"].values, regime=ds["regime_code"].values,
                          settled=ds["settled"].values)
    f, r = out["full"], out["reduced"]
    err = np.abs(r["peak_to_peak"] - f["peak_to_peak"]) / f["peak_to_peak"]
    same = r["regime"] == f["regime"]
    return dict(study=study, rpms=list(rpms), reduction=reduction, wall_full_s=f["wall_s"],
                wall_reduced_s=r["wall_s"], steps_full=f["steps"], steps_reduced=r["steps"],
                max_relative_error_per_speed=err.reshape(len(rpms), -1).max(axis=1).tolist(),
                regimes_full=[[REGIMES[c] for c in row] for row in f["regime"]],
                regimes_reduced=[[REGIMES[c] for c in row] for row in r["regime"]],
                same_regime=bool(same.all()), settled_full=f["settled"].tolist(),
                settled_reduced=r["settled"].tolist())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", default=str(ROOT / "config" / "config.yaml"))
    ap.add_argument("--studies", default="", help="comma-separated (default: every study)")
    ap.add_argument("--rpms", default=",".join(f"{r:g}" for r in RPMS))
    ap.add_argument("--max-frequency", type=float, default=None, help="cut-off, Hz (default: the studies')")
    ap.add_argument("-o", "--output", default=str(ROOT / "results" / "benchmarks" / "reduced_model.json"))
    args = ap.parse_args()
    config = load_yaml(Path(args.config).read_bytes())
    studies = [s for s in args.studies.split(",") if s] or list(config["studies"])
    rpms = [float(x) for x in args.rpms.split(",")]
    rows = []
    print(f"rotorstudy {__version__} on {cpu_model()}: full against reduced model, speeds {rpms} rpm")
    print(f"{'study':<18} {'rpm':>7} {'max |dpp|/pp %':>15} {'regime full / reduced':<40} settled f/r")
    for study in studies:
        row = compare(config, study, rpms, args.max_frequency)
        rows.append(row)
        for i, rpm in enumerate(rpms):
            reg = f"{','.join(row['regimes_full'][i])} / {','.join(row['regimes_reduced'][i])}"
            print(f"{study:<18} {rpm:>7.0f} {100 * row['max_relative_error_per_speed'][i]:>15.3f} {reg:<40} "
                  f"{row['settled_full'][i]}/{row['settled_reduced'][i]}")
        print(f"{study:<18} wall {row['wall_full_s']:.1f} s -> {row['wall_reduced_s']:.1f} s "
              f"({row['wall_full_s'] / row['wall_reduced_s']:.2f}x), steps {row['steps_full']} -> "
              f"{row['steps_reduced']}, cut-off {row['reduction']['max_frequency']:g} Hz", flush=True)
    res = dict(rotorstudy_version=__version__, cpu_model=cpu_model(), cpus=os.cpu_count(), rows=rows)
    write_json(res, args.output)


if __name__ == "__main__":
    main()
