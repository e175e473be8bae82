"""Figures of periodic branches: the branch along speed and over its sweep's bifurcation diagram."""
from __future__ import annotations

import numpy as np

from .output import _plt
from .sweeps import bifurcation_figure


BIFURCATION_COLOURS = {"period-doubling": "tab:red", "fold": "tab:green", "Neimark-Sacker": "tab:purple"}


def _branch_along_speed(branch, sweep, spool):
    """``(per, speed, converged, stable)`` of a periodic branch: the spool's rpm per reference rpm,
    the orbits' speeds of that spool, and masks of the converged and the stable orbits."""
    from ..io import spool_speed_per_rpm

    per = spool_speed_per_rpm(sweep, spool)
    ok = branch["converged"].values.astype(bool)
    return per, branch["rpm"].values * per, ok, branch["stable"].values.astype(bool) & ok


def _draw_branch(ax, speed, y, ok, stable, label, colours=("k", "k"), labelled=None):
    """One quantity of a periodic branch along speed: solid between stable orbits, dashed on every
    segment with an unstable end, the stable orbits as dots and the unstable ones as open markers
    (an orbit with no converged neighbour shows by its marker alone; ``labelled``: the legend
    entries made already)."""
    labelled = set() if labelled is None else labelled
    for i in range(len(speed) - 1):
        if not (ok[i] and ok[i + 1]):
            continue
        kind = "stable" if stable[i] and stable[i + 1] else "unstable"
        ax.plot(speed[i:i + 2], y[i:i + 2], "-" if kind == "stable" else "--", lw=1.2,
                color=colours[0] if kind == "stable" else colours[1],
                label=None if kind in labelled else f"{label}, {kind}")
        labelled.add(kind)
    unstable = ok & ~stable
    ax.plot(speed[stable], y[stable], "o", color=colours[0], ms=3.5,
            label=None if "stable orbit" in labelled else "stable orbit")
    ax.plot(speed[unstable], y[unstable], "o", mfc="white", mec=colours[1], ms=3.5, mew=0.8,
            label=None if "unstable orbit" in labelled else "unstable orbit")
    labelled.update({"stable orbit", "unstable orbit"})
    return labelled


#: the branch states with no periodic orbit of the forcing period, as bands: the words a state


#: starts with (study.branches.ORBIT_STATES), the band's colour and its legend


ORBITLESS_BANDS = (("chaotic", "0.85", "chaotic (Lyapunov exponent > 0): no orbit"),
                   ("quasi-periodic", "navajowhite", "quasi-periodic (a second frequency): no orbit"),
                   ("subharmonic", "palegreen", "a line at p/q of the forcing (subharmonic or locked torus): not shot"))


def _mark_orbitless(ax, branch, per):
    """The speeds where the branch says no periodic orbit of the forcing period attracts (chaos,
    or what the longer test found instead) as bands each a grid step wide, coloured by
    :data:`ORBITLESS_BANDS`; returns the words of the kinds drawn."""
    if "state" not in branch:
        return set()
    rpm = branch["rpm"].values
    states = [str(v) for v in branch["state"].values]
    edges = np.concatenate([[rpm[0] - 50.0], 0.5 * (rpm[1:] + rpm[:-1]), [rpm[-1] + 50.0]])  # halfway to each neighbour
    drawn = set()
    for words, colour, label in ORBITLESS_BANDS:
        for i in [i for i, st in enumerate(states) if st.startswith(words)]:
            ax.axvspan(edges[i] * per, edges[i + 1] * per, color=colour, lw=0, zorder=0,
                       label=None if words in drawn else label)
            drawn.add(words)
    return drawn


def _mark_bifurcations(ax, bifurcations, per, suffix=""):
    """The located stability changes as vertical lines coloured by type; returns the types drawn."""
    seen = set()
    for c in bifurcations:
        ax.axvline(float(c["rpm"]) * per, color=BIFURCATION_COLOURS.get(c["type"], "k"), lw=0.9, ls=":",
                   label=None if c["type"] in seen else f"{c['type']}{suffix}")
        seen.add(c["type"])
    return seen


def periodic_branch_figure(branch, sweep, node: int, spool: str, study: str, bifurcations: list):
    """The periodic orbits found by shooting over the sweep they explain: peak-to-peak y of the
    node on the orbit (solid where stable, dashed where unstable) beside the sweep's recorded
    peak-to-peak (dots), and the largest Floquet multiplier's modulus with the located
    stability changes marked by their type."""
    plt = _plt()
    fig, (ax, axm) = plt.subplots(2, 1, figsize=(9.5, 6.4), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    per, b_speed, ok, stable = _branch_along_speed(branch, sweep, spool)
    pp = branch["peak_to_peak"].sel(node=node, direction="y").values * 1e6
    for b in sweep["branch"].values:
        ax.plot(sweep[f"rpm_{spool}"].sel(branch=b).values,
                sweep["peak_to_peak"].sel(branch=b, node=node, direction="y").values * 1e6, ".", color="0.6", ms=3,
                label="sweep (time integration)" if b == sweep["branch"].values[0] else None)
    _draw_branch(ax, b_speed, pp, ok, stable, "periodic orbit", colours=("tab:blue", "tab:red"))
    ax.set_ylabel(f"node {node} y peak-to-peak (um)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    mod = branch["multiplier_modulus"].max("multiplier").values
    axm.plot(b_speed, mod, "o-", ms=2.5, lw=0.8, color="k")
    axm.axhline(1.0, color="0.5", lw=0.8)
    seen = _mark_bifurcations(axm, bifurcations, per)
    seen |= _mark_orbitless(axm, branch, per)
    _mark_orbitless(ax, branch, per)
    axm.set_ylabel("largest |Floquet multiplier|")
    axm.set_xlabel(f"{spool} speed (rpm)")
    axm.grid(alpha=0.3)
    if seen:
        axm.legend(fontsize=7)
    steps = branch.attrs.get("steps_per_revolution")
    ax.set_title(f"{study}: periodic orbits by shooting over the forcing period ({len(bifurcations)} stability "
                 "changes located" + (f"; {steps} steps per revolution" if steps else "") + ")", fontsize=9)
    fig.tight_layout()
    return fig


def orbits_over_bifurcation_figure(sweep, branch, node: int, spool: str, fig_name: str, description: str,
                                   bifurcations: list):
    """A study's bifurcation diagram (:func:`bifurcation_figure`, the sweep's Poincare points) with
    the periodic orbits found by shooting drawn over it at the same section: each of the orbit's
    section points along speed, solid where the orbit is stable and dashed where it is unstable,
    and the located stability changes as vertical lines by type."""
    fig = bifurcation_figure(sweep, node, spool, fig_name, description, section="common")
    ax = fig.axes[0]
    per, speed, ok, stable = _branch_along_speed(branch, sweep, spool)
    points = branch["poincare_common"].sel(node=node, direction="y").values * 1e6  # (rpm, sample)
    labelled = set()
    for k in range(points.shape[1]):
        _draw_branch(ax, speed, points[:, k], ok, stable, "periodic orbit (shooting)", colours=("tab:purple", "tab:red"),
                     labelled=labelled)
    _mark_bifurcations(ax, bifurcations, per, " (located)")
    _mark_orbitless(ax, branch, per)
    ax.legend(fontsize=7, markerscale=3, loc="best", ncol=2)
    ax.set_title(ax.get_title() + f"\nlines: periodic orbits by shooting ({int(ok.sum())} of {len(ok)} converged, "
                 f"{len(bifurcations)} stability changes)", fontsize=9)
    fig.tight_layout()
    return fig
