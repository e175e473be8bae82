"""Across an ensemble of engines: how often each conclusion holds, and how far each measured
quantity spreads beside the paper's value and the default engine's.

Reads the tables each member's jobs wrote (``conclusions.csv``, ``table3.csv``,
``critical_speeds.csv``, the SFD tables) as rows of strings (:func:`read_table_rows`); the
member named :data:`DEFAULT` is the engine file itself, reported beside the ensemble and not
counted in it.
"""
from __future__ import annotations

import json

import numpy as np

from ..io import write_csv, write_text

#: the member that is the engine file as it is
DEFAULT = "default"


def conclusion_rows(findings: dict) -> list:
    """Per claim: the default engine's verdict, and how many of the other members it holds,
    fails or is undecided on, with each member's verdict.

    ``findings``: member -> rows of its ``conclusions.csv`` (the same claims in the same order).
    """
    members = [m for m in findings if m != DEFAULT]
    first = next(iter(findings.values()))
    rows = []
    for k, claim in enumerate(first):
        verdicts = {m: findings[m][k]["verdict"] for m in findings}
        if any(findings[m][k]["id"] != claim["id"] for m in findings):
            raise ValueError(f"claim {claim['id']}: the members' conclusion tables list other claims at row {k}")
        counts = {v: sum(verdicts[m] == v for m in members) for v in ("holds", "fails", "undecided")}
        row = dict(id=claim["id"], source=claim["source"], claim=claim["claim"],
                   default=verdicts.get(DEFAULT, "-"), members=len(members), **counts)
        if counts["holds"] == len(members) and members:
            row["summary"] = "holds on every member"
        elif counts["fails"] == len(members) and members:
            row["summary"] = "fails on every member"
        elif counts["undecided"] == len(members) and members:
            row["summary"] = "undecided on every member"
        else:
            row["summary"] = f"holds on {counts['holds']} of {len(members)}"
        row.update({f"verdict_{m}": verdicts[m] for m in findings})
        rows.append(row)
    return rows


def _number(x) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def member_quantities(table3: list, critical: list, sfd: dict, conclusions: list) -> dict:
    """One member's quantities: ``name -> (value, unit, paper value)``.

    Table 3's frequencies, the first critical speeds (run-up sweep and linearised) and the
    frequency of the mode each is (``mode_frequency_hz``: the paper gives none), each SFD
    efficiency (run-up branch, at the no-oil resonance) and each figure's regime agreement.
    """
    out = {}
    for r in table3:
        out[f"table3 mode {r['mode']}"] = (_number(r["rotorstudy_hz"]), "Hz", _number(r["paper_model_hz"]))
    for r in critical:
        out[f"critical speed {r['spool']} (sweep)"] = (_number(r.get("sweep_rpm")), "rpm", _number(r["paper_rpm"]))
        out[f"critical speed {r['spool']} (linearised)"] = (_number(r["linearised_rpm"]), "rpm", _number(r["paper_rpm"]))
        if "mode_frequency_hz" in r:  # the mode of the linearised engine that the critical speed is
            out[f"critical mode {r['spool']}"] = (_number(r["mode_frequency_hz"]), "Hz", float("nan"))
    for table, rows in sfd.items():
        for r in rows:
            out[f"{table} {r['parameter']} = {_number(r['value_si']):g}"] = (
                _number(r["efficiency_resonance_percent"]), "%", _number(r.get("paper_efficiency_percent")))
    for r in conclusions:
        nums = json.loads(r.get("numbers") or "{}")
        if r["id"].startswith("Fig") and "agreement" in nums:
            out[f"{r['id']} regime agreement"] = (100.0 * float(nums["agreement"]), "%", 100.0)
    return out


def quantity_rows(quantities: dict) -> list:
    """Per quantity: the paper's value, the default engine's, and the other members' min, median
    and max, with each member's value (``quantities``: member -> :func:`member_quantities`)."""
    members = [m for m in quantities if m != DEFAULT]
    names = list(dict.fromkeys(n for q in quantities.values() for n in q))
    rows = []
    for name in names:
        vals = np.array([quantities[m].get(name, (np.nan,))[0] for m in members], float)
        unit, paper = next((q[name][1], q[name][2]) for q in quantities.values() if name in q)
        ok = vals[np.isfinite(vals)]
        row = dict(quantity=name, unit=unit, paper=paper,
                   default=quantities.get(DEFAULT, {}).get(name, (np.nan,))[0],
                   min=float(ok.min()) if len(ok) else np.nan, median=float(np.median(ok)) if len(ok) else np.nan,
                   max=float(ok.max()) if len(ok) else np.nan, members=int(len(ok)))
        row["paper_within_spread"] = bool(len(ok) and np.isfinite(paper) and ok.min() <= paper <= ok.max())
        row.update({f"value_{m}": quantities[m].get(name, (np.nan,))[0] for m in quantities})
        rows.append(row)
    return rows


def write_ensemble_tables(conclusions: list, quantities: list, csv_conclusions, csv_quantities, md_path,
                          heading: str) -> None:
    """``ensemble_conclusions.csv``, ``ensemble_quantities.csv`` and ``ensemble.md``."""
    write_csv(csv_conclusions, conclusions, list(conclusions[0]), [
        heading, "per claim of config/paper_conclusions.yaml: the default engine's verdict and how many of the "
        "other members it holds, fails or is undecided on (rotorstudy.conclusions.ensemble)"])
    write_csv(csv_quantities, quantities, list(quantities[0]), [
        heading, "per quantity: the paper's value, the default engine's, the members' min/median/max and each "
        "member's value; paper_within_spread: the paper's value lies between the members' min and max"])
    n = conclusions[0]["members"]
    lines = [f"# {heading}", "",
             f"{n} members besides the default engine (the engine file itself, on the same coarse grid). A claim "
             "that fails on every member is a finding about this class of engine, not a bug.", "",
             "| id | claim | default | holds | fails | undecided | summary |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in conclusions:
        lines.append(f"| {r['id']} | {r['claim']} | {r['default']} | {r['holds']} | {r['fails']} | {r['undecided']} | "
                     f"{r['summary']} |")
    lines += ["", "| quantity | unit | paper | default | min | median | max | paper within spread |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for q in quantities:
        cells = [_fmt(q[k]) for k in ("paper", "default", "min", "median", "max")]
        within = "-" if not np.isfinite(float(q["paper"])) else ("yes" if q["paper_within_spread"] else "no")
        lines.append(f"| {q['quantity']} | {q['unit']} | " + " | ".join(cells) + f" | {within} |")
    write_text(md_path, "\n".join(lines) + "\n")


def _fmt(x) -> str:
    x = float(x)
    if not np.isfinite(x):
        return "-"
    return f"{x:.0f}" if abs(x) >= 1000 else f"{x:.3g}"


VERDICT_COLOURS = {"holds": "#1a9850", "fails": "#d73027", "undecided": "#bdbdbd"}


def conclusions_figure(conclusions: list):
    """Members (columns, the default engine first) against claims (rows), coloured by verdict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    members = [k[len("verdict_"):] for k in conclusions[0] if k.startswith("verdict_")]
    members = sorted(members, key=lambda m: (m != DEFAULT, m))
    codes = {"holds": 0, "fails": 1, "undecided": 2}
    grid = np.array([[codes[r[f"verdict_{m}"]] for m in members] for r in conclusions])
    cmap = matplotlib.colors.ListedColormap([VERDICT_COLOURS[v] for v in codes])
    fig, ax = plt.subplots(figsize=(2.2 + 0.45 * len(members), 1.0 + 0.28 * len(conclusions)))
    ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=2.5, aspect="auto", interpolation="nearest")
    ax.set_xticks(range(len(members)), members, rotation=45, ha="right")
    ax.set_yticks(range(len(conclusions)), [f"{r['id']}  ({r['holds']}/{r['members']})" for r in conclusions], fontsize=8)
    ax.set_xticks(np.arange(-0.5, len(members)), minor=True)
    ax.set_yticks(np.arange(-0.5, len(conclusions)), minor=True)
    ax.grid(which="minor", color="white", linewidth=1.0)
    ax.tick_params(which="minor", length=0)
    ax.set_title("the paper's claims on each engine (holds / members)", fontsize=10)
    fig.legend(handles=[Patch(color=c, label=v) for v, c in VERDICT_COLOURS.items()], loc="lower center", ncol=3,
               frameon=False, fontsize=8)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def quantities_figure(quantities: list):
    """The critical speeds and the Table 6-7 efficiencies over the members (box of min-max, the
    median and each member as dots), the default engine and the paper marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = [("critical speed", "first critical speeds (rpm)"), ("table6", "Table 6 efficiency (%)"),
              ("table7", "Table 7 efficiency (%)")]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.5), gridspec_kw={"width_ratios": [1, 3, 3]})
    for ax, (prefix, title) in zip(axes, groups):
        rows = [q for q in quantities if q["quantity"].startswith(prefix) and "(linearised)" not in q["quantity"]]
        for i, q in enumerate(rows):
            vals = [v for k, v in q.items() if k.startswith("value_") and k != f"value_{DEFAULT}"]
            vals = np.array(vals, float)
            ax.plot([i] * len(vals), vals, "o", color="0.5", markersize=4, alpha=0.7,
                    label="members" if i == 0 else None)
            ax.plot(i, q["default"], "D", color="tab:blue", markersize=6, label="default engine" if i == 0 else None)
            ax.plot(i, q["paper"], "*", color="tab:red", markersize=10, label="paper" if i == 0 else None)
        ax.set_xticks(range(len(rows)), [q["quantity"].replace(prefix, "").strip() for q in rows], rotation=60,
                      ha="right", fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=3, frameon=False, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig
