"""Two runs of a study side by side, speed by speed: how often the motion class agrees and how
far the settled peak-to-peak differs (for instance the full model against the reduced one).

    python benchmarks/compare_studies.py RESULTS_A RESULTS_B [-o comparison.json]

RESULTS_A and RESULTS_B are ``results/`` folders of two finished studies (their
``sweeps/<study>.nc``). Per study and over all: the share of (speed, recorded node) pairs in the
same class (periodic, quasi-periodic, chaotic, diverged), the same over the speeds RESULTS_A
settled, and, over the speeds both runs settled
as periodic at every recorded node, the median, 90th percentile and share within 0.5 % of the
relative peak-to-peak difference (y). Prints a table, writes JSON.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from rotorstudy.analysis.regimes import REGIMES  # noqa: E402
from rotorstudy.comparison import regime_class  # noqa: E402
from run import cpu_model, write_json  # noqa: E402
from rotorstudy.io import read_dataset


def compare_sweeps(a: xr.Dataset, b: xr.Dataset) -> dict:
    """Class agreement and peak-to-peak differences of two gathered sweeps (first branch)."""
    a, b = a.isel(branch=0), b.isel(branch=0)
    if not np.array_equal(a["rpm"].values, b["rpm"].values):
        raise ValueError("the two sweeps have different speed grids")
    cls_a = np.vectorize(lambda c: regime_class(REGIMES[int(c)]))(a["regime_code"].values)
    cls_b = np.vectorize(lambda c: regime_class(REGIMES[int(c)]))(b["regime_code"].values)
    periodic = (np.all(cls_a == "periodic", axis=1) & np.all(cls_b == "periodic", axis=1)
                & (a["settled"].values == 1) & (b["settled"].values == 1))
    pa = a["peak_to_peak"].sel(direction="y").values
    pb = b["peak_to_peak"].sel(direction="y").values
    err = (np.abs(pb - pa) / pa)[periodic].ravel()
    settled_a = a["settled"].values == 1  # the speeds the first run settled (the criterion)
    return dict(pairs=int(cls_a.size), same_class=int((cls_a == cls_b).sum()),
                settled_pairs=int(cls_a[settled_a].size), settled_same_class=int((cls_a == cls_b)[settled_a].sum()),
                settled_periodic_speeds=int(periodic.sum()), ptp_differences=err.tolist())


def summary(err) -> dict:
    err = np.asarray(err)
    if not len(err):
        return dict(median_percent=float("nan"), p90_percent=float("nan"), within_half_percent=float("nan"))
    return dict(median_percent=100 * float(np.median(err)), p90_percent=100 * float(np.percentile(err, 90)),
                within_half_percent=100 * float(np.mean(err < 5e-3)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a", type=Path)
    ap.add_argument("b", type=Path)
    ap.add_argument("-o", "--output", default=str(ROOT / "results" / "benchmarks" / "compare_studies.json"))
    args = ap.parse_args()
    rows, pairs, same, errs, spairs, ssame = [], 0, 0, [], 0, 0
    print(f"{'study':<34} {'same class':>10} {'of settled':>10} {'periodic':>8} {'median':>7} {'p90':>6} {'<0.5%':>6}")
    for path in sorted((args.a / "sweeps").glob("*.nc")):
        other = args.b / "sweeps" / path.name
        if not other.exists():
            continue
        r = compare_sweeps(read_dataset(path), read_dataset(other))
        s = summary(r["ptp_differences"])
        rows.append(dict(study=path.stem, **{k: v for k, v in r.items() if k != "ptp_differences"}, **s))
        pairs, same, errs = pairs + r["pairs"], same + r["same_class"], errs + r["ptp_differences"]
        spairs, ssame = spairs + r["settled_pairs"], ssame + r["settled_same_class"]
        print(f"{path.stem:<34} {100 * r['same_class'] / r['pairs']:>9.1f}% "
              f"{100 * r['settled_same_class'] / max(r['settled_pairs'], 1):>9.1f}% {r['settled_periodic_speeds']:>8d} "
              f"{s['median_percent']:>6.2f}% {s['p90_percent']:>5.2f}% {s['within_half_percent']:>5.0f}%")
    total = dict(pairs=pairs, same_class_percent=100 * same / max(pairs, 1), settled_pairs=spairs,
                 settled_same_class_percent=100 * ssame / max(spairs, 1), **summary(errs))
    n_periodic = sum(r["settled_periodic_speeds"] for r in rows)
    print(f"{'all':<34} {total['same_class_percent']:>9.1f}% {total['settled_same_class_percent']:>9.1f}% "
          f"{n_periodic:>8d} {total['median_percent']:>6.2f}% "
          f"{total['p90_percent']:>5.2f}% {total['within_half_percent']:>5.0f}%")
    write_json(dict(a=str(args.a), b=str(args.b), cpu_model=cpu_model(), studies=rows, all=total), args.output)


if __name__ == "__main__":
    main()
