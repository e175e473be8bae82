"""Regime tables of the bifurcation studies and their comparison with the paper's text."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .analysis.regimes import REGIMES, regime_intervals
from .io import write_csv


def regime_class(label: str) -> str:
    """Coarse class used to compare with the paper: periodic, quasi-periodic, chaotic, diverged."""
    return "periodic" if label.startswith("period-") else label


def figure_regimes(ds, node: int, spool: str, branch: str | None = None):
    """(own-rotor speeds, labels) of one figure's node along one sweep branch."""
    b = branch or str(ds["branch"].values[0])
    speeds = ds[f"rpm_{spool}"].sel(branch=b).values
    codes = ds["regime_code"].sel(branch=b, node=node).values
    return speeds, [REGIMES[int(c)] for c in codes]


def write_regime_table(ds, node: int, spool: str, path) -> list:
    """``regimes_<figure>.csv``: speed intervals with their regime, per sweep branch."""
    rows = []
    for b in ds["branch"].values:
        speeds, labels = figure_regimes(ds, node, spool, str(b))
        for lo, hi, lab in regime_intervals(speeds, labels):
            rows.append(dict(branch=str(b), from_rpm=float(lo), to_rpm=float(hi), regime=lab))
    write_csv(path, rows, ["branch", "from_rpm", "to_rpm", "regime"],
              [f"regimes of node {node} against the speed of {spool} (rpm); rule: rotorstudy.analysis.regimes"])
    return rows


def _boundaries(speeds, classes):
    return [(0.5 * (speeds[i] + speeds[i + 1]), classes[i], classes[i + 1])
            for i in range(len(speeds) - 1) if classes[i] != classes[i + 1]]


def compare_with_paper(fig: str, speeds, labels, paper: dict) -> dict:
    """Per paper interval: the share of our speeds in each class; per paper boundary: the nearest of ours."""
    classes = [regime_class(l) for l in labels]
    speeds = np.asarray(speeds, float)
    rows = []
    for lo, hi, cls in paper.get("intervals", []):
        inside = (speeds >= lo) & (speeds <= hi)
        if not inside.any():
            continue
        share = {c: float(np.mean([k == c for k, m in zip(classes, inside) if m])) for c in set(classes)}
        agree = share.get(cls, 0.0) if cls != "mixed" else float("nan")
        ours = max(share, key=share.get)
        rows.append(dict(interval=f"{lo:.0f}-{hi:.0f}", paper=cls, ours_dominant=ours, agreement=agree))
    ours_b = _boundaries(speeds, classes)
    bounds = []
    ivs = paper.get("intervals", [])
    for (lo1, hi1, c1), (lo2, hi2, c2) in zip(ivs[:-1], ivs[1:]):
        b = hi1
        if ours_b:
            nearest = min(ours_b, key=lambda x: abs(x[0] - b))
            bounds.append(dict(paper_rpm=b, paper=f"{c1} -> {c2}", ours_rpm=nearest[0],
                               ours=f"{nearest[1]} -> {nearest[2]}", difference_rpm=nearest[0] - b))
        else:
            bounds.append(dict(paper_rpm=b, paper=f"{c1} -> {c2}", ours_rpm=float("nan"), ours="no change",
                               difference_rpm=float("nan")))
    return dict(figure=fig, text=paper.get("text", ""), intervals=rows, boundaries=bounds,
                ours_sequence=" -> ".join(f"{lab} [{lo:.0f}-{hi:.0f}]" for lo, hi, lab in
                                          regime_intervals(speeds, classes)))


def write_comparison_markdown(comparisons: list, path) -> None:
    """``regimes_vs_paper.md``: the paper's sequences and boundaries beside ours."""
    lines = ["# Motion regimes: the paper's Section 4 text beside rotorstudy's measured regimes", "",
             "Comparison only: nothing in the model is tuned to these. Classes: periodic (any period-n),",
             "quasi-periodic, chaotic; 'agreement' is the share of our grid speeds inside the paper's interval",
             "that fall in the paper's class. Speeds in rpm of the figure's own rotor. Labels from",
             "rotorstudy.analysis.regimes (Poincare period, 0-1 test); run-up branch.", ""]
    for c in comparisons:
        lines += [f"## {c['figure']}", "", f"Paper: {c['text']}", "", f"rotorstudy: {c['ours_sequence']}", ""]
        if c["intervals"]:
            lines += ["| paper interval | paper | ours (dominant) | agreement |", "| --- | --- | --- | --- |"]
            for r in c["intervals"]:
                ag = "-" if np.isnan(r["agreement"]) else f"{100 * r['agreement']:.0f} %"
                lines.append(f"| {r['interval']} | {r['paper']} | {r['ours_dominant']} | {ag} |")
            lines.append("")
        if c["boundaries"]:
            lines += ["| paper boundary | paper change | nearest change of ours | ours | difference (rpm) |",
                      "| --- | --- | --- | --- | --- |"]
            for b in c["boundaries"]:
                ours = "-" if np.isnan(b["ours_rpm"]) else f"{b['ours_rpm']:.0f}"
                diff = "-" if np.isnan(b["difference_rpm"]) else f"{b['difference_rpm']:+.0f}"
                lines.append(f"| {b['paper_rpm']:.0f} | {b['paper']} | {ours} | {b['ours']} | {diff} |")
            lines.append("")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
