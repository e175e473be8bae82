"""Regime tables of the bifurcation studies and their comparison with the paper's text."""
from __future__ import annotations


import numpy as np

from .analysis.regimes import REGIMES, VERDICT_WORDS, VERDICTS, regime_intervals
from .io import LEAST_STEPS, WORK_COUNTS, unsettled, write_csv, write_text


def regime_class(label: str) -> str:
    """Coarse class used to compare with the paper: periodic, quasi-periodic, chaotic, diverged."""
    return "periodic" if label.startswith("period-") else label


def verdict_count(ds, verdict: str) -> int:
    """How many speeds of a sweep (one branch) have ``verdict`` (0 in a dataset without verdicts)."""
    return int((ds["verdict"].values == VERDICTS.index(verdict)).sum()) if "verdict" in ds else 0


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
        # every class with the largest share, in a fixed order: a tie is reported as one (a
        # set's order of strings changes with the interpreter's hash seed from run to run)
        top = max(share.values())
        ours = " / ".join(sorted(c for c, v in share.items() if v == top))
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
    ivs = paper.get("intervals", [])
    # half-open intervals (the last closed), so that a boundary speed counts once
    scored = [(speeds >= lo) & ((speeds < hi) if k < len(ivs) - 1 else (speeds <= hi))
              for k, (lo, hi, cls) in enumerate(ivs) if cls != "mixed"]
    wanted = [cls for lo, hi, cls in ivs if cls != "mixed"]
    hits = n = 0
    for mask, cls in zip(scored, wanted):
        hits += sum(k == cls for k, m in zip(classes, mask) if m)
        n += int(mask.sum())
    overall = hits / n if n else float("nan")
    return dict(figure=fig, text=paper.get("text", ""), intervals=rows, boundaries=bounds, overall_agreement=overall,
                speeds_compared=n,
                ours_sequence=" -> ".join(f"{lab} [{lo:.0f}-{hi:.0f}]" for lo, hi, lab in
                                          regime_intervals(speeds, classes)))


def write_comparison_markdown(comparisons: list, path) -> None:
    """``regimes_vs_paper.md``: the paper's sequences and boundaries beside ours."""
    lines = ["# Motion regimes: the paper's Section 4 text beside rotorstudy's measured regimes", "",
             "Comparison only: nothing in the model is tuned to these. Classes: periodic (any period-n),",
             "quasi-periodic, chaotic; 'agreement' is the share of our grid speeds inside the paper's interval",
             "that fall in the paper's class. Speeds in rpm of the figure's own rotor. Labels from",
             "rotorstudy.analysis.regimes (Poincare period, 0-1 test); run-up branch.", ""]
    lines += ["| figure | speeds compared | agreement | unsettled speeds | "
              f"{VERDICT_WORDS['periodic_at_nodes']} |", "| --- | --- | --- | --- | --- |"]
    for c in comparisons:
        ag = "-" if not c["speeds_compared"] else f"{100 * c['overall_agreement']:.0f} %"
        lines.append(f"| {c['figure']} | {c['speeds_compared']} | {ag} | {c.get('unsettled', '-')} | "
                     f"{c.get('periodic_at_nodes', '-')} |")
    lines.append("")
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
    write_text(path, "\n".join(lines) + "\n")


def steady_state_rows(datasets: dict) -> list:
    """Per study and branch: how many speeds settled, and the transient lengths used (revolutions)."""
    rows = []
    for study, ds in datasets.items():
        for b in ds["branch"].values:
            sel = ds.sel(branch=b)
            ok = ~sel["diverged"].values.astype(bool)
            settled = sel["settled"].values[ok].astype(bool) if "settled" in sel else np.zeros(ok.sum(), bool)
            steady = (sel["verdict"].values[ok] == VERDICTS.index("steady_irregular")) if "verdict" in sel \
                else np.zeros(ok.sum(), bool)
            chaotic = (sel["verdict"].values[ok] == VERDICTS.index("chaotic_state")) if "verdict" in sel \
                else np.zeros(ok.sum(), bool)
            at_nodes = (sel["verdict"].values[ok] == VERDICTS.index("periodic_at_nodes")) if "verdict" in sel \
                else np.zeros(ok.sum(), bool)
            tr = sel["transient_revolutions"].values[ok] if "transient_revolutions" in sel else np.full(ok.sum(), np.nan)
            q = np.nanpercentile(tr, [0, 25, 50, 75, 100]) if np.isfinite(tr).any() else [np.nan] * 5
            work = {k: int(sel[k].values.sum()) for k in WORK_COUNTS if k in sel}  # machine-independent work
            if LEAST_STEPS in sel:  # what the test's rules require of those verdicts
                least = sel[LEAST_STEPS].values[ok]
                work[LEAST_STEPS] = int(least.sum()) if (least >= 0).all() else -1
            rows.append(dict(study=study, branch=str(b), speeds=int(len(ok)), diverged=int((~ok).sum()),
                             settled=int(settled.sum()), settled_percent=round(100.0 * settled.mean(), 1) if len(settled) else 0.0,
                             steady_irregular=int(steady.sum()), chaotic_state=int(chaotic.sum()),
                             periodic_at_nodes=int(at_nodes.sum()),
                             unsettled=int(unsettled(sel).sum()),
                             transient_min=float(q[0]), transient_q25=float(q[1]), transient_median=float(q[2]),
                             transient_q75=float(q[3]), transient_max=float(q[4]),
                             residual_median=float(np.nanmedian(sel["settle_residual"].values[ok]))
                             if "settle_residual" in sel and ok.any() else float("nan"), **work))
    return rows


def write_steady_states(datasets: dict, path) -> list:
    rows = steady_state_rows(datasets)
    write_csv(path, rows, list(rows[0]), [
        "steady states of every sweep (rotorstudy.solver.steady_state): speeds that settled (repeat to the tolerance),",
        "that are steady but irregular (stationary statistics above it), that are chaotic (the chaos test), that are",
        "periodic at the recorded nodes but irregular in the full state (a steady_irregular or chaotic_state whose nodes",
        "the classification calls period-n: periodic_at_nodes), and unsettled at the transient's cap;",
        "and the transient integrated before the record (revolutions of the reference spool: min, quartiles, max);",
        "the work: time steps, Newton updates, link-force evaluations and LU factorizations (the same on any machine),",
        "and least_steps, the fewest steps after which the steady-state test's rules can give the same verdicts, whatever",
        "the motion (a motion steady from each speed's first step settles after that many; -1: not recorded)"])
    return rows


VERDICT_EXPLANATION_FIELDS = ["study", "branch", "rpm", "verdict", "node_regimes", "settle_residual",
                              "settle_statistics_residual", "largest_coordinate", "largest_coordinate_residual",
                              "coordinates_above_tolerance", "lyapunov_per_s", "lyapunov_standard_error",
                              "transient_revolutions"]


def settle_tolerance(ds) -> float:
    """The settle tolerance a sweep's speeds were tested to (its ``integration`` attribute)."""
    import json

    return float(json.loads(ds.attrs.get("integration", "{}")).get("settle_tolerance", float("nan")))


def verdict_explanation_rows(datasets: dict) -> list:
    """Per study, branch and speed whose verdict is not settled while every recorded node is
    period-n (steady_irregular or chaotic_state refined to periodic_at_nodes, and unsettled):
    which recorded coordinates kept it from settling and by how much (each coordinate's orbit
    and statistics residuals of the last test, relative to its node's peak-to-peak, above
    the study's settle tolerance), and the state's largest Lyapunov exponent where the chaos test
    measured it."""
    rows = []
    for study, ds in datasets.items():
        if "verdict" not in ds or "coordinate_residual" not in ds:
            continue
        tol = settle_tolerance(ds)
        for b in ds["branch"].values:
            sel = ds.sel(branch=b)
            for i, rpm in enumerate(sel["rpm"].values):
                verdict = VERDICTS[int(sel["verdict"].values[i])]
                labels = [REGIMES[int(c)] for c in sel["regime_code"].values[i]]
                if verdict == "settled" or bool(sel["diverged"].values[i]) or \
                        not all(lab.startswith("period-") for lab in labels):
                    continue
                per = np.maximum(sel["coordinate_residual"].values[i], sel["coordinate_statistics_residual"].values[i])
                names = [f"node {int(nd)} {d}" for nd in sel["node"].values for d in sel["direction"].values]
                flat = per.ravel()
                order = [j for j in np.argsort(-np.nan_to_num(flat, nan=-1.0)) if np.isfinite(flat[j])]
                rows.append(dict(
                    study=study, branch=str(b), rpm=float(rpm), verdict=verdict,
                    node_regimes="; ".join(f"node {int(nd)}: {lab}" for nd, lab in zip(sel["node"].values, labels)),
                    settle_residual=float(sel["settle_residual"].values[i]),
                    settle_statistics_residual=float(sel["settle_statistics_residual"].values[i]),
                    largest_coordinate=names[order[0]] if order else "",
                    largest_coordinate_residual=float(flat[order[0]]) if order else float("nan"),
                    coordinates_above_tolerance="; ".join(f"{names[j]} {flat[j]:.2g}" for j in order if flat[j] > tol),
                    lyapunov_per_s=float(sel["lyapunov_exponent"].values[i]),
                    lyapunov_standard_error=float(sel["lyapunov_standard_error"].values[i]),
                    transient_revolutions=float(sel["transient_revolutions"].values[i])))
    return rows


def write_verdict_explanations(datasets: dict, path) -> list:
    rows = verdict_explanation_rows(datasets)
    tols = sorted({settle_tolerance(ds) for ds in datasets.values()})
    write_csv(path, rows, VERDICT_EXPLANATION_FIELDS, [
        "every speed not settled whose recorded nodes the classification calls period-n, and why: its verdict",
        f"(periodic_at_nodes: {VERDICT_WORDS['periodic_at_nodes']}), the last test's residuals (relative to the",
        "node's peak-to-peak; settle tolerance " + ", ".join(f"{t:g}" for t in tols) + "), the coordinate with the largest of its orbit and",
        "statistics residuals and every one above the tolerance, the chaos test's exponent (1/s; NaN: not tested)"])
    return rows


def parameter_map_rows(datasets: list, values: list, variants: list, node: int, spool: str) -> list:
    """Per support variant and parameter value: where the motion first diverges or whirls backward.

    ``datasets[k]`` is the gathered sweep of ``(variants[k], values[k])``.
    """
    rows = []
    for ds, value, variant in zip(datasets, values, variants):
        sel = ds.isel(branch=0)
        speeds = sel[f"rpm_{spool}"].values
        div = sel["diverged"].values.astype(bool)
        back = (sel["whirl_direction"].sel(node=node).values < -0.5) if "whirl_direction" in sel else np.zeros_like(div)
        labels = [REGIMES[int(c)] for c in sel["regime_code"].sel(node=node).values]
        counts = {c: int(sum(regime_class(l) == c for l in labels)) for c in ("periodic", "quasi-periodic", "chaotic")}
        rows.append(dict(variant=variant, value=float(value), speeds=int(len(speeds)), diverged=int(div.sum()),
                         first_diverged_rpm=float(speeds[div][0]) if div.any() else float("nan"),
                         backward_whirl=int(back.sum()),
                         first_backward_rpm=float(speeds[back][0]) if back.any() else float("nan"), **counts,
                         unsettled=int(unsettled(sel).sum())))
    return rows


#: the multiplier crossing that each route the paper names would be; None: not a local
#: bifurcation of a periodic orbit (the paper's "explosive" and "inverse" bifurcations)
ROUTE_CROSSINGS = {"period-doubling": "period-doubling", "inverse period-doubling": "period-doubling",
                   "Neimark-Sacker": "Neimark-Sacker", "fold": "fold", "explosive": None, "inverse": None}
ROUTE_FIELDS = ["figure", "study", "paper_rpm", "paper_route", "ours_rpm", "ours_type", "ours_sense",
                "difference_rpm", "verdict", "nearest_rpm", "nearest_state"]

#: a located change within this share of the paper's speed counts as the paper's route found
ROUTE_SPEED_SHARE = 0.10


def route_rows(figure: str, study: str, routes: list, changes: list | None, speed_factor: float,
               branch_range: tuple | None, points: list | None = None) -> list:
    """The paper's named routes of one figure beside the stability changes of its study's
    periodic branch (:func:`rotorstudy.study.periodic_branch`).

    Parameters
    ----------
    routes : list of dict
        ``{"rpm": own-rotor speed, "route": name}`` (``config/paper_regimes.yaml``).
    changes : list of dict or None
        The branch's bifurcation table rows (reference-spool rpm, ``type``, the largest
        multiplier below and above); ``None`` if no branch was computed for the study.
    speed_factor : float
        The figure's rotor speed per reference-spool rpm.
    branch_range : (float, float) or None
        Own-rotor speeds of the branch's first and last converged orbits.
    points : list of dict, optional
        The branch's speeds: ``{"rpm": own-rotor speed, "state": what is there}`` (the
        orbit and its stability, or chaos with its Lyapunov exponent): the one nearest the
        paper's speed is reported beside each route, which shows a route absent (a stable orbit,
        or no orbit at all) where no change of its type is located near it.

    Returns
    -------
    list of dict
        One row per route (:data:`ROUTE_FIELDS`): the nearest change of the same crossing type
        (any type if none has it), a verdict (``same type, within 10 %`` when it lies within
        :data:`ROUTE_SPEED_SHARE` of the paper's speed; else, with ``points``, what the branch
        has at its speed nearest the paper's: a stable or unstable orbit, chaos, or a failed
        solve) and that speed with its state.
    """
    rows = []
    for r in routes:
        paper_rpm, name = float(r["rpm"]), str(r["route"])
        row = dict(figure=figure, study=study, paper_rpm=paper_rpm, paper_route=name, ours_rpm=float("nan"),
                   ours_type="", ours_sense="", difference_rpm=float("nan"), nearest_rpm=float("nan"), nearest_state="")
        near = min(points, key=lambda pt: abs(float(pt["rpm"]) - paper_rpm)) if points else None
        if near is not None:
            row.update(nearest_rpm=float(near["rpm"]), nearest_state=str(near["state"]))
        crossing = ROUTE_CROSSINGS.get(name, None)
        if changes is None:
            row["verdict"] = "no periodic branch computed for this study"
            rows.append(row)
            continue
        if crossing is None:
            row["verdict"] = "not a local bifurcation of a periodic orbit: nothing for shooting to locate"
            rows.append(row)
            continue
        same = [c for c in changes if c["type"] == crossing]
        if changes:
            c = min(same or changes, key=lambda c: abs(float(c["rpm"]) * speed_factor - paper_rpm))
            ours = float(c["rpm"]) * speed_factor
            loses = float(c["largest_multiplier_low"]) < 1.0 < float(c["largest_multiplier_high"])
            row.update(ours_rpm=ours, ours_type=c["type"], difference_rpm=ours - paper_rpm,
                       ours_sense="loses stability with speed" if loses else "regains stability with speed")
            if same and abs(ours - paper_rpm) <= ROUTE_SPEED_SHARE * paper_rpm:
                row["verdict"] = "same type, within 10 %"
                rows.append(row)
                continue
        speeds = [float(pt["rpm"]) for pt in points] if points else []
        if speeds and not min(speeds) <= paper_rpm <= max(speeds):
            row["verdict"] = "outside the speeds of the branch"
        elif near is not None:  # absent near the paper's speed: what the branch has there instead
            what = str(near["state"])
            if what.startswith("chaotic"):
                there = "no periodic orbit attracts at the branch's nearest speed (chaotic)"
            elif "periodic orbit" in what:
                there = f"the orbit is {what.split(' periodic orbit')[0]} at the branch's nearest speed"
            else:
                there = f"at the branch's nearest speed: {what.split(' (')[0]}"
            lead = ("same type, more than 10 % away" if same else
                    "no change of this type" if changes else "no stability change on the branch")
            row["verdict"] = f"{lead}; {there}"
        elif branch_range is None or not branch_range[0] <= paper_rpm <= branch_range[1]:
            row["verdict"] = "outside the speeds where the branch converged"
        elif not changes:
            row["verdict"] = "no stability change on the branch: the orbit stays stable"
        else:
            row["verdict"] = ("same type, more than 10 % away" if same
                              else "no change of this type; nearest of another type shown")
        rows.append(row)
    return rows
