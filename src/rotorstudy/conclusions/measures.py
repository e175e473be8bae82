"""The measured numbers the criteria compare, each a function of one study's evidence.

Every measure returns ``(value, part)``: the number, or None with a :class:`Part` saying why it
cannot be told (the study is not in the config, or its region has too few speeds).
"""
from __future__ import annotations

import numpy as np

from .evidence import Evidence, StudyEvidence
from .verdicts import Part, Settings, fmt


def study(ev: Evidence, role: str) -> tuple:
    """``(StudyEvidence or None, Part or None)``: the study of a role, or why there is none."""
    if role in ev.studies:
        return ev.studies[role], None
    return None, Part(f"no study has the role {role} in this config", None)


def share(mask: np.ndarray, region: np.ndarray, s: Settings, what: str) -> tuple:
    """The share of a region's speeds where ``mask`` holds; None below ``s.min_speeds`` speeds."""
    n = int(region.sum())
    if n < s.min_speeds:
        return None, Part(f"{what}: {n} speeds in the region, fewer than {s.min_speeds}", None)
    return float(np.mean(mask[region])), None


def regular_share(st: StudyEvidence, s: Settings, lo=-np.inf, hi=np.inf) -> tuple:
    """Share of the speeds in ``[lo, hi)`` where every recorded node is periodic (a diverged
    speed counts as not periodic): the stability measure of the criteria."""
    return share(st.all_periodic(), st.region(lo, hi), s, f"{st.name} {_region_text(lo, hi)}")


def class_share(st: StudyEvidence, node: int, names, s: Settings, lo=-np.inf, hi=np.inf) -> tuple:
    """Share of the speeds in ``[lo, hi)`` where ``node``'s class is one of ``names``."""
    if node not in st.classes:
        return None, Part(f"{st.name} does not record node {node}", None)
    return share(np.isin(st.classes[node], list(names)), st.region(lo, hi), s,
                 f"{st.name} node {node} {_region_text(lo, hi)}")


def vc_share(st: StudyEvidence, s: Settings, lo=-np.inf, hi=np.inf) -> tuple:
    """Share of the speeds in ``[lo, hi)`` where a VC line is at least ``s.vc_ratio`` of the
    unbalance line at some recorded node (0 where the study has no rolling bearing)."""
    return share(st.vc_significant(s.vc_ratio), st.region(lo, hi), s, f"{st.name} VC {_region_text(lo, hi)}")


def resonance_peak(st: StudyEvidence, node: int, s: Settings) -> tuple:
    """``((height m, rotor1 rpm), None)`` of the largest peak-to-peak of ``node`` below
    ``s.resonance_rpm_max``, or ``(None, Part)``."""
    if node not in st.peak_to_peak:
        return None, Part(f"{st.name} does not record node {node}", None)
    region = st.region(hi=s.resonance_rpm_max) & np.isfinite(st.peak_to_peak[node])
    if region.sum() < s.min_speeds:
        return None, Part(f"{st.name}: {int(region.sum())} speeds below {s.resonance_rpm_max:.0f} rpm", None)
    i = int(np.flatnonzero(region)[np.argmax(st.peak_to_peak[node][region])])
    return (float(st.peak_to_peak[node][i]), float(st.rpm[i])), None


def irregular_span(st: StudyEvidence, names, lo: float) -> float:
    """The speed range (rotor1 rpm) above ``lo`` where some recorded node's class is one of
    ``names``: their count times the grid step."""
    return float(np.sum(st.any_class(names) & st.region(lo))) * st.grid_step()


def first_speed(st: StudyEvidence, node: int, name: str, lo: float) -> float:
    """The lowest rotor1 rpm at or above ``lo`` where ``node``'s class is ``name`` (inf: none)."""
    hit = (st.classes[node] == name) & st.region(lo)
    return float(st.rpm[hit][0]) if hit.any() else float("inf")


def routes_to_chaos(st: StudyEvidence, window: int) -> dict:
    """The two routes of the paper along the run-up, counted per recorded node.

    ``period-doubling``: a node's Poincare period doubles between two neighbouring speeds (p to
    2p, periodic at both) and the node is chaotic within ``window`` further speeds;
    ``explosive``: periodic at one speed and chaotic at the next, with no period doubling and no
    quasi-periodic speed between (a sudden onset of chaos). Sweep-level signatures, not located
    bifurcations: the speed grid bounds what they can resolve.
    """
    out = {"period-doubling": 0, "explosive": 0}
    for n in st.nodes:
        c, p = st.classes[n], st.periods[n]
        for i in range(len(c) - 1):
            if c[i] == "periodic" and c[i + 1] == "periodic" and p[i] > 0 and p[i + 1] == 2 * p[i]:
                if np.any(c[i + 2:i + 2 + window] == "chaotic"):
                    out["period-doubling"] += 1
            elif c[i] == "periodic" and c[i + 1] == "chaotic":
                out["explosive"] += 1
    return out


def _region_text(lo, hi) -> str:
    if np.isfinite(lo) and np.isfinite(hi):
        return f"{lo:.0f}-{hi:.0f} rpm"
    if np.isfinite(lo):
        return f"above {lo:.0f} rpm"
    if np.isfinite(hi):
        return f"below {hi:.0f} rpm"
    return "all speeds"


def comparison_part(label: str, a: float | None, b: float | None, margin: float, a_name: str, b_name: str,
                    unknown: list) -> Part:
    """The part "``a`` exceeds ``b`` by more than ``margin``", or the first reason it cannot be told."""
    if a is None or b is None:
        return unknown[0] if unknown else Part(f"{label}: not measured", None)
    ok = a - b > margin
    sign = ">" if a > b else "<="
    return Part(f"{label}: {a_name} {fmt(a)} {sign} {b_name} {fmt(b)} (difference {a - b:+.2f}, margin {margin:g})",
                bool(ok), {f"{label}:{a_name}": a, f"{label}:{b_name}": b})
