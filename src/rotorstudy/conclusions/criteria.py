"""Each of the paper's conclusions and quantitative claims as a criterion on a study's results.

A criterion is a function ``(evidence, settings, **params) -> [Part, ...]`` registered under its
name with the words that state it (:data:`CRITERIA`); ``config/paper_conclusions.yaml`` names the
criterion of each claim and its parameters. Stability is the share of speeds at which every
recorded node is periodic (:func:`rotorstudy.conclusions.measures.regular_share`); a difference
of shares counts above ``share_margin``, of peak heights above ``amplitude_margin``, of peak
speeds above one grid step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .evidence import Evidence
from .measures import (class_share, comparison_part, first_speed, irregular_span, regular_share, resonance_peak,
                       routes_to_chaos, vc_share)
from .measures import study as study_of
from .verdicts import Part, Settings, fmt


@dataclass(frozen=True)
class Criterion:
    name: str
    words: str  # a template filled with the settings' fields and the claim's parameters
    check: object


CRITERIA: dict = {}


def criterion(name: str, words: str):
    def register(fn):
        CRITERIA[name] = Criterion(name, words, fn)
        return fn
    return register


def _difference(ev, s, label, role_a, role_b, measure, margin=None) -> Part:
    """The part "the measure of role_a exceeds that of role_b by more than the margin"."""
    sa, pa = study_of(ev, role_a)
    sb, pb = study_of(ev, role_b)
    unknown = [p for p in (pa, pb) if p]
    a = b = None
    if not unknown:
        a, qa = measure(sa)
        b, qb = measure(sb)
        unknown = [p for p in (qa, qb) if p]
    return comparison_part(label, a, b, s.share_margin if margin is None else margin, role_a, role_b, unknown)


@criterion("vc_low_speed",
           "(a) in the studies with rolling bearings, the share of speeds with a VC line (a ball-pass order, its "
           "octave or its sidebands with the rotation) >= {vc_ratio} of the unbalance line is larger below {low_speed_rpm:.0f} rpm than above it; below it, (b) larger at 10 um "
           "than at 1 um clearance (no rub, Group1; rub, ratio 1.5), (c) larger with rub than without (Group2, "
           "1 um); (d) the stability (share of speeds with every recorded node periodic) below it is lower "
           "where a VC line occurs than where none does")
def vc_low_speed(ev: Evidence, s: Settings) -> list:
    low = s.low_speed_rpm

    def low_vc(st):
        return vc_share(st, s, hi=low)

    comparisons = [_difference(ev, s, "(b) VC share, no rub", "norub_stiff_large", "norub_stiff_small", low_vc),
                   _difference(ev, s, "(b) VC share, rub", "nlrub_r15_large", "nlrub_r15_small", low_vc),
                   _difference(ev, s, "(c) VC share", "nlrub_r15_small", "norub_soft_small", low_vc)]
    bearing_roles = [r for r in ("norub_stiff_small", "norub_stiff_large", "norub_soft_small", "nlrub_r15_small",
                                 "nlrub_r10_small", "nlrub_r15_large", "nlrub_r10_large") if r in ev.studies]
    if not bearing_roles:
        return [Part("(a) no study with rolling bearings in this config", None)] + comparisons
    sts = [ev.studies[r] for r in bearing_roles]
    vc = np.concatenate([st.vc_significant(s.vc_ratio) for st in sts])
    rpm = np.concatenate([st.rpm for st in sts])
    stable = np.concatenate([st.all_periodic() for st in sts])
    lo_m, hi_m = rpm < low, rpm >= low
    if lo_m.sum() < s.min_speeds or hi_m.sum() < s.min_speeds:
        first = Part(f"(a) {int(lo_m.sum())} speeds below and {int(hi_m.sum())} above {low:.0f} rpm", None)
    else:
        first = comparison_part("(a) VC share", float(vc[lo_m].mean()), float(vc[hi_m].mean()), s.share_margin,
                                "below", "above", [])
    with_vc, without = lo_m & vc, lo_m & ~vc
    if with_vc.sum() < s.min_speeds or without.sum() < s.min_speeds:
        last = Part(f"(d) below {low:.0f} rpm, {int(with_vc.sum())} speeds with a VC line and "
                    f"{int(without.sum())} without", None)
    else:
        last = comparison_part("(d) stability below", float(stable[without].mean()), float(stable[with_vc].mean()),
                               s.share_margin, "without VC", "with VC", [])
    return [first] + comparisons + [last]


@criterion("no_rub_stability",
           "without rub, the stability (share of speeds with every recorded node periodic) is larger (a) on the "
           "Group2 (softer) supports than on Group1 at 1 um clearance and (b) at 1 um than at 10 um on Group1")
def no_rub_stability(ev: Evidence, s: Settings) -> list:
    def stab(st):
        return regular_share(st, s)

    return [_difference(ev, s, "(a) stability", "norub_soft_small", "norub_stiff_small", stab),
            _difference(ev, s, "(b) stability", "norub_stiff_small", "norub_stiff_large", stab)]


def _steps(ev: Evidence, table: str) -> tuple:
    rows = ev.sfd_tables.get(table)
    if not rows:
        return None, Part(f"{table}: not written by this study", None)
    steps = {}
    for r in rows:
        steps.setdefault(str(r["parameter"]), []).append((float(r["value_si"]), float(r["efficiency_resonance_percent"]),
                                                          float(r.get("paper_efficiency_percent", np.nan))))
    return steps, None


@criterion("sfd_design",
           "in Tables 6 and 7 (run-up branch, at the no-oil resonance): (a) the smallest clearance gives the "
           "largest efficiency of the clearance step, at least 80 %; (b) the viscosity and the length steps each "
           "change the efficiency by more than the radius step; (c) the radius step changes it by less than "
           "{table_points:g} points")
def sfd_design(ev: Evidence, s: Settings) -> list:
    parts = []
    for table in ("table6", "table7"):
        steps, why = _steps(ev, table)
        if why:
            parts.append(why)
            continue
        if not all(k in steps for k in ("clearance", "mu", "length", "radius")):
            parts.append(Part(f"{table}: has the steps {sorted(steps)}, not clearance, mu, length, radius", None))
            continue
        clear = sorted(steps["clearance"])  # smallest clearance first
        best = clear[0][1]
        parts.append(Part(f"{table} (a) smallest clearance {clear[0][0] * 1e3:g} mm: {best:.1f} % "
                          f"(step's largest {max(e for _, e, _ in clear):.1f} %)",
                          bool(best >= max(e for _, e, _ in clear) and best >= 80.0), {f"{table}:smallest_c": best}))
        span = {k: max(e for _, e, _ in v) - min(e for _, e, _ in v) for k, v in steps.items()}
        parts.append(Part(f"{table} (b) ranges: mu {span['mu']:.1f}, length {span['length']:.1f}, "
                          f"radius {span['radius']:.1f} points",
                          bool(span["mu"] > span["radius"] and span["length"] > span["radius"]),
                          {f"{table}:range_{k}": v for k, v in span.items()}))
        parts.append(Part(f"{table} (c) radius range {span['radius']:.1f} < {s.table_points:g} points",
                          bool(span["radius"] < s.table_points)))
    return parts


@criterion("rub_regimes_and_routes",
           "(a) with rub on linear supports and (b) on nonlinear supports, each of periodic, quasi-periodic and "
           "chaotic motion is found at {min_speeds} or more speeds at the recorded nodes; along the run-ups with "
           "rub, (c) a period doubling followed by chaos within {route_window} grid speeds and (d) an explosive "
           "onset (periodic to chaotic between neighbouring speeds) each occur at least once")
def rub_regimes_and_routes(ev: Evidence, s: Settings) -> list:
    parts, routes = [], {"period-doubling": 0, "explosive": 0}
    for label, roles in (("(a) linear supports", ("linrub_high", "linrub_low")),
                         ("(b) nonlinear supports", ("nlrub_r15_small", "nlrub_r10_small", "nlrub_r15_large",
                                                      "nlrub_r10_large"))):
        sts = [ev.studies[r] for r in roles if r in ev.studies]
        if not sts:
            parts.append(Part(f"{label}: no study in this config", None))
            continue
        counts = {c: int(sum(np.sum(st.any_class([c])) for st in sts)) for c in ("periodic", "quasi-periodic", "chaotic")}
        parts.append(Part(f"{label}: speeds periodic {counts['periodic']}, quasi-periodic {counts['quasi-periodic']}, "
                          f"chaotic {counts['chaotic']}", bool(min(counts.values()) >= s.min_speeds),
                          {f"{label}:{k}": v for k, v in counts.items()}))
        for st in sts:
            for k, v in routes_to_chaos(st, s.route_window).items():
                routes[k] += v
    if not any(r in ev.studies for r in ("linrub_high", "linrub_low", "nlrub_r15_small", "nlrub_r10_small",
                                         "nlrub_r15_large", "nlrub_r10_large")):
        return parts
    parts.append(Part(f"(c) period doublings into chaos: {routes['period-doubling']}", routes["period-doubling"] > 0,
                      {"period-doubling": routes["period-doubling"]}))
    parts.append(Part(f"(d) explosive onsets: {routes['explosive']}", routes["explosive"] > 0,
                      {"explosive": routes["explosive"]}))
    return parts


@criterion("nonlinear_against_linear_supports",
           "with rub (k_c 1e9 N/m, Group2, ratio 1.5, 1 um) on nonlinear against linear supports: (a) the share of "
           "speeds below {low_speed_rpm:.0f} rpm with a VC line >= {vc_ratio} of the unbalance line is larger; "
           "(b) the speed range above {high_speed_rpm:.0f} rpm where a recorded node is chaotic or quasi-periodic "
           "is wider by more than {share_margin} of that range")
def nonlinear_against_linear_supports(ev: Evidence, s: Settings) -> list:
    parts = [_difference(ev, s, "(a) VC share", "nlrub_r15_small", "linrub_high",
                         lambda st: vc_share(st, s, hi=s.low_speed_rpm))]
    nl, p1 = study_of(ev, "nlrub_r15_small")
    lin, p2 = study_of(ev, "linrub_high")
    if p1 or p2:
        return parts + [p1 or p2]
    width = max(float(nl.rpm[-1]), float(lin.rpm[-1])) - s.high_speed_rpm
    if width <= 0:
        return parts + [Part(f"(b) no speed above {s.high_speed_rpm:.0f} rpm", None)]
    a = irregular_span(nl, ("chaotic", "quasi-periodic"), s.high_speed_rpm)
    b = irregular_span(lin, ("chaotic", "quasi-periodic"), s.high_speed_rpm)
    ca = irregular_span(nl, ("chaotic",), s.high_speed_rpm)
    cb = irregular_span(lin, ("chaotic",), s.high_speed_rpm)
    parts.append(Part(f"(b) chaotic or quasi-periodic above {s.high_speed_rpm:.0f} rpm: nonlinear {a:.0f} rpm, "
                      f"linear {b:.0f} rpm (chaotic alone {ca:.0f} and {cb:.0f} rpm)",
                      bool(a - b > s.share_margin * width), {"span_nonlinear_rpm": a, "span_linear_rpm": b}))
    return parts


@criterion("rub_parameters",
           "with rub, the stability (share of speeds with every recorded node periodic) changes with the speed "
           "ratio (1.5 against 1.0, mean over both clearances) by less than (a) it rises from the higher to the "
           "lower rub stiffness (linear supports) and (b) it rises from 10 um to 1 um clearance (mean over both "
           "ratios); (c) both rises exceed {share_margin}")
def rub_parameters(ev: Evidence, s: Settings) -> list:
    stab = {}
    for role in ("nlrub_r15_small", "nlrub_r10_small", "nlrub_r15_large", "nlrub_r10_large", "linrub_high", "linrub_low"):
        st, why = study_of(ev, role)
        if why:
            return [why]
        stab[role], why = regular_share(st, s)
        if why:
            return [why]
    ratio = 0.5 * (abs(stab["nlrub_r15_small"] - stab["nlrub_r10_small"])
                   + abs(stab["nlrub_r15_large"] - stab["nlrub_r10_large"]))
    kc = stab["linrub_low"] - stab["linrub_high"]
    clear = 0.5 * ((stab["nlrub_r15_small"] - stab["nlrub_r15_large"]) + (stab["nlrub_r10_small"] - stab["nlrub_r10_large"]))
    nums = {"ratio_effect": ratio, "rub_stiffness_effect": kc, "clearance_effect": clear}
    return [Part(f"(a) speed ratio effect {fmt(ratio)} < rub stiffness effect {fmt(kc)}", bool(ratio < kc), nums),
            Part(f"(b) speed ratio effect {fmt(ratio)} < clearance effect {fmt(clear)}", bool(ratio < clear)),
            Part(f"(c) rub stiffness effect {fmt(kc)} and clearance effect {fmt(clear)} > {s.share_margin:g}",
                 bool(kc > s.share_margin and clear > s.share_margin))]


@criterion("critical_speed",
           "the first peak of node {node}'s response at its own spool's order on the run-up sweep (Figs 10a/11a "
           "configuration) is within {critical_speed_tolerance:.0%} of the paper's speed")
def critical_speed(ev: Evidence, s: Settings, node: int) -> list:
    rows = [r for r in ev.critical_speeds if int(r["node"]) == int(node)]
    if not rows or not np.isfinite(float(rows[0].get("sweep_rpm", np.nan))):
        return [Part(f"node {node}: no critical speed measured by this study", None)]
    r = rows[0]
    paper, ours = float(r["paper_rpm"]), float(r["sweep_rpm"])
    err = ours / paper - 1.0
    lin = float(r.get("linearised_rpm", np.nan))
    return [Part(f"{r['spool']} {ours:.0f} rpm against {paper:.0f} ({100 * err:+.1f} %; linearised {fmt(lin, 0)} rpm)",
                 bool(abs(err) <= s.critical_speed_tolerance), {"critical_rpm": ours, "paper_rpm": paper,
                                                                "error_percent": 100 * err})]


@criterion("sfd_levels",
           "each efficiency of the table (run-up branch, at the no-oil resonance) is within {table_points:g} "
           "points of the paper's")
def sfd_levels(ev: Evidence, s: Settings, table: str) -> list:
    steps, why = _steps(ev, table)
    if why:
        return [why]
    pairs = [(k, v, e, p) for k, vals in steps.items() for v, e, p in vals if np.isfinite(p)]
    if not pairs:
        return [Part(f"{table}: no paper values to compare", None)]
    within = [abs(e - p) <= s.table_points for _, _, e, p in pairs]
    worst = max(pairs, key=lambda x: abs(x[2] - x[3]))
    return [Part(f"{sum(within)} of {len(pairs)} within {s.table_points:g} points (worst: {worst[0]} {worst[1]:g}, "
                 f"{worst[2]:.1f} % against {worst[3]:.1f} %)", bool(all(within)),
                 {"within": int(sum(within)), "compared": len(pairs),
                  **{f"{k}={v:g}": e for k, v, e, _ in pairs}})]


@criterion("sfd_trends",
           "along each step of the table the efficiency rises from its first to its last value, as in the paper "
           "(clearance falling, viscosity, length and radius rising), by more than 0 points")
def sfd_trends(ev: Evidence, s: Settings, table: str) -> list:
    steps, why = _steps(ev, table)
    if why:
        return [why]
    parts = []
    for k, vals in steps.items():
        rise = vals[-1][1] - vals[0][1]
        parts.append(Part(f"{k}: {vals[0][1]:.1f} -> {vals[-1][1]:.1f} %", bool(rise > 0), {f"{k}_rise": rise}))
    return parts


@criterion("regime_sequence",
           "at least {agreement:.0%} of the figure's grid speeds inside the paper's intervals (mixed ones left out) "
           "are in the paper's class (run-up branch, the figure's node)")
def regime_sequence(ev: Evidence, s: Settings, figure: str) -> list:
    c = ev.regime_agreement.get(figure)
    if c is None:
        return [Part(f"{figure}: not drawn by this study", None)]
    if not c["speeds_compared"]:
        return [Part(f"{figure}: no speed inside the paper's classed intervals", None)]
    ag = float(c["overall_agreement"])
    return [Part(f"{100 * ag:.0f} % of {c['speeds_compared']} speeds; ours: {c['ours_sequence']}",
                 bool(ag >= s.agreement), {"agreement": ag, "speeds_compared": int(c["speeds_compared"])})]


@criterion("period_one_range",
           "node {node}'s period-1 speed range (period-1 speeds times the grid step) is wider in the first study "
           "than in the second by more than {share_margin} of the sweep's range")
def period_one_range(ev: Evidence, s: Settings, node: int, more: str, less: str) -> list:
    a, pa = study_of(ev, more)
    b, pb = study_of(ev, less)
    if pa or pb:
        return [pa or pb]
    ra = float(np.sum((a.classes[node] == "periodic") & (a.periods[node] == 1))) * a.grid_step()
    rb = float(np.sum((b.classes[node] == "periodic") & (b.periods[node] == 1))) * b.grid_step()
    width = float(a.rpm[-1] - a.rpm[0])
    return [Part(f"period 1 over {ra:.0f} rpm ({more}) against {rb:.0f} rpm ({less})",
                 bool(ra - rb > s.share_margin * width), {f"{more}_rpm": ra, f"{less}_rpm": rb})]


@criterion("resonance_shift",
           "node {node}'s resonance peak (largest peak-to-peak below {resonance_rpm_max:.0f} rpm) in the first study "
           "is {height} than in the reference by more than {amplitude_margin:.0%}, at a {speed} speed by more than "
           "one grid step")
def resonance_shift(ev: Evidence, s: Settings, node: int, study: str, reference: str, height: str, speed: str) -> list:
    a, pa = study_of(ev, study)
    b, pb = study_of(ev, reference)
    if pa or pb:
        return [pa or pb]
    pk_a, qa = resonance_peak(a, node, s)
    pk_b, qb = resonance_peak(b, node, s)
    if qa or qb:
        return [qa or qb]
    (ha, wa), (hb, wb) = pk_a, pk_b
    rel = ha / hb - 1.0
    shift = wa - wb
    step = max(a.grid_step(), b.grid_step())
    h_ok = rel > s.amplitude_margin if height == "higher" else rel < -s.amplitude_margin
    w_ok = shift > step if speed == "higher" else shift < -step
    nums = {"height_um": 1e6 * ha, "reference_height_um": 1e6 * hb, "rpm": wa, "reference_rpm": wb}
    return [Part(f"height {1e6 * ha:.2f} um against {1e6 * hb:.2f} um ({100 * rel:+.0f} %)", bool(h_ok), nums),
            Part(f"at {wa:.0f} rpm against {wb:.0f} rpm ({shift:+.0f} rpm, grid step {step:.0f})", bool(w_ok))]


@criterion("more_periodic_less_chaotic",
           "node {node} is periodic at a larger share and chaotic at a smaller share of the speeds in the first "
           "study than in the reference, each by more than {share_margin}")
def more_periodic_less_chaotic(ev: Evidence, s: Settings, node: int, study: str, reference: str) -> list:
    return [_difference(ev, s, "periodic share", study, reference,
                        lambda st: class_share(st, node, ["periodic"], s)),
            _difference(ev, s, "chaotic share", reference, study,
                        lambda st: class_share(st, node, ["chaotic"], s))]


@criterion("supports_with_rub",
           "with rub (k_c 1e9 N/m, Group2, ratio 1.5, 1 um), on nonlinear against linear supports: (1) node "
           "{node}'s resonance peak is lower by more than {amplitude_margin:.0%}; (2) its quasi-periodic share below "
           "{low_speed_rpm:.0f} rpm is larger by more than {share_margin}; (3) its first chaotic speed above "
           "{low_speed_rpm:.0f} rpm is lower by more than one grid step")
def supports_with_rub(ev: Evidence, s: Settings, node: int) -> list:
    height = resonance_shift(ev, s, node, "nlrub_r15_small", "linrub_high", "lower", "lower")[0]
    parts = [Part(f"(1) {height.text}", height.holds, height.numbers)]
    parts.append(_difference(ev, s, "(2) quasi-periodic share", "nlrub_r15_small", "linrub_high",
                             lambda st: class_share(st, node, ["quasi-periodic"], s, hi=s.low_speed_rpm)))
    nl, p1 = study_of(ev, "nlrub_r15_small")
    lin, p2 = study_of(ev, "linrub_high")
    if p1 or p2:
        return parts + [p1 or p2]
    a, b = first_speed(nl, node, "chaotic", s.low_speed_rpm), first_speed(lin, node, "chaotic", s.low_speed_rpm)
    step = max(nl.grid_step(), lin.grid_step())
    if not np.isfinite(a):
        parts.append(Part(f"(3) no chaotic speed above {s.low_speed_rpm:.0f} rpm on nonlinear supports", False))
    else:
        parts.append(Part(f"(3) first chaotic speed {a:.0f} rpm (nonlinear) against {fmt(b, 0)} rpm (linear)",
                          bool(b - a > step), {"first_chaotic_nonlinear_rpm": a, "first_chaotic_linear_rpm": b}))
    return parts


@criterion("high_speed_stability",
           "above {high_speed_rpm:.0f} rpm node {node} is periodic at a larger share of the speeds in the first "
           "study than in the reference, by more than {share_margin}")
def high_speed_stability(ev: Evidence, s: Settings, node: int, study: str, reference: str) -> list:
    return [_difference(ev, s, "periodic share at high speed", study, reference,
                        lambda st: class_share(st, node, ["periodic"], s, lo=s.high_speed_rpm))]
