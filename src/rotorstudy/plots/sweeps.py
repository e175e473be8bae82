"""Figures of gathered sweeps: bifurcation diagrams, response and waterfall against speed, parameter maps."""
from __future__ import annotations

import textwrap

import numpy as np

from ..analysis.regimes import VERDICT_WORDS, VERDICTS
from ..io import reference_spool, unsettled
from .output import _plt


REGIME_COLOURS = {"period-1": "k", "period-2": "tab:blue", "period-3": "tab:cyan", "period-4": "tab:green",
                  "period-5": "tab:olive", "period-6": "tab:olive", "period-7": "tab:olive", "period-8": "tab:olive",
                  "quasi-periodic": "tab:orange", "chaotic": "tab:red", "diverged": "m"}


#: the legend's words for the marks along the top edge of a bifurcation diagram
UNSETTLED_MARK = "unsettled: no verdict at the transient's cap (top edge)"
PERIODIC_AT_NODES_MARK = VERDICT_WORDS["periodic_at_nodes"] + " (below the top edge)"


def verdict_is(ds, verdict: str) -> np.ndarray:
    """Where a sweep's (one branch's) verdict is ``verdict`` (none in a dataset without verdicts)."""
    if "verdict" not in ds:
        return np.zeros(ds.sizes["rpm"], bool)
    return ds["verdict"].values == VERDICTS.index(verdict)


#: the legend's words for the speeds a step-convergence run marks
STEP_CHANGE_MARK = "class or verdict changes at 4x the steps (step_convergence.csv)"


def bifurcation_figure(ds, node: int, spool: str, fig_name: str, description: str, section: str = "common",
                       marked=None, mark_label: str = STEP_CHANGE_MARK):
    """Poincare displacement against the rotor's own speed, coloured by the measured regime.

    With run-up and run-down branches, the run-down points are drawn hollow.
    Speeds whose transient reached its cap without a verdict (``verdict``
    unsettled) are drawn grey, with a cross along the top edge; speeds periodic at
    the recorded nodes but irregular in the full state (``periodic_at_nodes``) keep
    their nodes' colour with a diamond just below it; diverged speeds as crosses on
    the speed axis. ``marked``: reference-spool speeds (rpm) drawn as red rings along the
    bottom edge with ``mark_label`` (the speeds whose class or verdict changes with the step).
    Every mark is in the legend.
    """
    from ..analysis.regimes import REGIMES

    plt = _plt()
    var = "poincare_common" if section == "common" and "poincare_common" in ds else f"poincare_{spool}"
    fig, ax = plt.subplots(figsize=(9.5, 6.0))
    seen = set()
    for b in ds["branch"].values:
        p = ds[var].sel(branch=b, node=node, direction="y").values * 1e6  # (rpm, sample)
        speed = ds[f"rpm_{spool}"].sel(branch=b).values
        codes = ds["regime_code"].sel(branch=b, node=node).values if "regime_code" in ds else np.zeros(len(speed), int)
        labels = np.array([REGIMES[int(c)] if "regime_code" in ds else "period-1" for c in codes])
        hollow = str(b) == "down"
        loose = unsettled(ds.sel(branch=b))
        labels = np.where(loose & (labels != "diverged"), "unsettled", labels)  # no regime without a verdict
        # one artist per regime and branch (one per speed made drawing and saving slow)
        for label in [r for r in REGIMES if r in labels] + sorted(set(labels) - set(REGIMES)):
            rows = labels == label
            col = REGIME_COLOURS.get(label, "0.6")
            if label == "diverged":  # no motion to draw: a cross on the axis, the legend's own marker
                ax.plot(speed[rows], np.zeros(rows.sum()), "x", color=col, ms=6, mew=1.2, transform=ax.get_xaxis_transform(),
                        clip_on=False, label=None if label in seen else label)
                seen.add(label)
                continue
            x = np.broadcast_to(speed[rows, None], p[rows].shape)
            ok = np.isfinite(p[rows])
            ax.plot(x[ok], p[rows][ok], "o", ms=1.6, mfc="none" if hollow else col, mec=col, mew=0.5,
                    label=None if label in seen else label)
            seen.add(label)
        if loose.any():  # and a cross in a strip along the top edge, at the same height whatever the data
            ax.plot(speed[loose], np.full(loose.sum(), 0.985), "x", color="0.45", ms=4, mew=0.8,
                    transform=ax.get_xaxis_transform(), label=None if UNSETTLED_MARK in seen else UNSETTLED_MARK)
            seen.add(UNSETTLED_MARK)
        near = verdict_is(ds.sel(branch=b), "periodic_at_nodes")
        if near.any():  # periodic at the recorded nodes, irregular in the full state: a strip below the top edge
            ax.plot(speed[near], np.full(near.sum(), 0.955), "d", color="tab:purple", ms=3, mew=0.6,
                    mfc="none" if hollow else "tab:purple", transform=ax.get_xaxis_transform(),
                    label=None if PERIODIC_AT_NODES_MARK in seen else PERIODIC_AT_NODES_MARK)
            seen.add(PERIODIC_AT_NODES_MARK)
    if marked is not None and len(marked):
        first = ds.isel(branch=0)
        ratio = float(np.nanmedian(first[f"rpm_{spool}"].values / first["rpm"].values))
        ax.plot(np.asarray(marked, float) * ratio, np.full(len(marked), 0.03), "o", mfc="none", mec="tab:red", ms=6,
                mew=1.0, transform=ax.get_xaxis_transform(), clip_on=False, label=mark_label)
        seen.add(mark_label)
    ax.set_xlabel(f"{spool} speed (rpm)")
    ax.set_ylabel(f"node {node} y at the Poincare section (um)")
    one_spool = len([v for v in ds.data_vars if v.startswith("rpm_")]) == 1
    what = ("common period of the spools" if var == "poincare_common" and not one_spool
            else f"revolution of {spool}")
    branches = " (filled: run-up, hollow: run-down)" if len(ds["branch"]) > 1 else ""
    t_f = float(ds.attrs.get("forcing_period_revolutions", float("nan")))
    period = f"forcing period {t_f:g} {reference_spool(ds)} revolutions" if np.isfinite(t_f) else "no forcing period"
    ax.set_title(f"{fig_name}: {spool}, node {node} ({description})\nsection once per {what}; "
                 f"colour: regime of the motion with a verdict ({period}){branches}", fontsize=9)
    ax.grid(alpha=0.3)
    order = [r for r in REGIMES if r in seen] + [m for m in ("unsettled", UNSETTLED_MARK, PERIODIC_AT_NODES_MARK,
                                                             mark_label) if m in seen]
    handles, labels = ax.get_legend_handles_labels()
    by = dict(zip(labels, handles))
    names = [r for r in order if r in by]
    # below the axes, never over the data; every entry's marker at one size whatever it is drawn at
    ax.legend([legend_marker(by[r]) for r in names], names, fontsize=7, loc="upper center",
              bbox_to_anchor=(0.5, -0.13), ncol=min(3, max(1, len(names))), frameon=False)
    fig.tight_layout()
    return fig


#: the marker size of every legend entry, points
LEGEND_MARKER_SIZE = 5.0


def legend_marker(artist):
    """A legend handle with ``artist``'s marker and colours at :data:`LEGEND_MARKER_SIZE`: a regime's
    dots drawn at 1.6 pt and a mark's ring at 6 pt read alike in the legend."""
    from matplotlib.lines import Line2D

    return Line2D([], [], ls="none", marker=artist.get_marker(), ms=LEGEND_MARKER_SIZE,
                  mfc=artist.get_markerfacecolor(), mec=artist.get_markeredgecolor(),
                  mew=max(artist.get_markeredgewidth(), 0.8), color=artist.get_color())


def response_figure(ds, study: str, description: str):
    """Peak-to-peak x and y of every recorded node against the reference spool's speed (one
    panel per node; run-down dashed): a marker at every speed with a record (a speed between two
    diverged ones is drawn, not lost in a gap of the line), unsettled speeds crossed, diverged
    speeds as red crosses on the speed axis; each kind in the legend."""
    plt = _plt()
    nodes = [int(n) for n in ds["node"].values]
    fig, axes = plt.subplots(len(nodes), 1, figsize=(9.5, 2.6 * len(nodes) + 0.8), sharex=True, squeeze=False)
    ref = [v for v in ds.data_vars if v.startswith("rpm_")]
    speed = ds["rpm"].values
    for ax, node in zip(axes[:, 0], nodes):
        for b in ds["branch"].values:
            style = "--" if str(b) == "down" else "-"
            for d, col in (("x", "tab:blue"), ("y", "tab:red")):
                pp = ds["peak_to_peak"].sel(branch=b, node=node, direction=d).values * 1e6
                ax.plot(speed, pp, style, marker=".", ms=3, color=col, lw=1.0,
                        label=f"{d}" + (" (run-down)" if style == "--" else ""))
            loose = unsettled(ds.sel(branch=b))
            pp = ds["peak_to_peak"].sel(branch=b, node=node, direction="y").values * 1e6
            ax.plot(speed[loose], pp[loose], "x", color="0.4", ms=4, label="unsettled" if loose.any() else None)
            gone = ds["diverged"].sel(branch=b).values.astype(bool) if "diverged" in ds else np.zeros(len(speed), bool)
            if gone.any():
                ax.plot(speed[gone], np.zeros(gone.sum()), "x", color="m", ms=6, mew=1.2, clip_on=False,
                        transform=ax.get_xaxis_transform(), label="diverged (no record)")
        ax.set_ylabel(f"node {node}\npeak-to-peak (um)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", ncol=4)
    axes[-1, 0].set_xlabel(f"reference spool speed (rpm){'; ' + ', '.join(ref) + ' in the dataset' if ref else ''}")
    fig.suptitle(f"{study}: steady response against speed ({description})", fontsize=9)
    fig.tight_layout()
    return fig


def waterfall_figure(ds, node: int, study: str, description: str, branch: str | None = None):
    """Spectra of node y against speed as a colour map (log amplitude), orders of the reference
    spool on the vertical axis: the 1x, 2x, ... lines are horizontal, a component at a fixed
    frequency (a natural frequency) falls as 1/speed."""
    plt = _plt()
    b = branch if branch is not None else ds["branch"].values[0]
    amp = ds["spectrum"].sel(branch=b, node=node).values * 1e6  # (rpm, order)
    orders = ds["order"].values
    speed = ds["rpm"].values
    fig, ax = plt.subplots(figsize=(9.5, 5.2))
    finite = amp[np.isfinite(amp) & (amp > 0)]
    top = float(finite.max()) if finite.size else 1.0
    log_amp = np.log10(np.clip(np.nan_to_num(amp, nan=top * 1e-6), top * 1e-5, None))
    mesh = ax.pcolormesh(speed, orders, log_amp.T, shading="nearest", cmap="magma", vmin=np.log10(top) - 4,
                         vmax=np.log10(top))
    fig.colorbar(mesh, ax=ax, label="log10 amplitude of y (um)")
    ref = reference_spool(ds)
    ax.set_xlabel(f"{ref} (reference spool) speed (rpm)")
    ax.set_ylabel(f"frequency / {ref} speed (orders)")
    # wrapped to the axes' width: a study's long description used to run off the figure
    ax.set_title(textwrap.fill(f"{study}: node {node} y spectra against speed ({description}; {b} branch)", 95),
                 fontsize=9)
    fig.tight_layout()
    return fig


def parameter_map_figure(datasets: list, values: list, variants: list, spec: dict):
    """Regime of the map's node against speed (x) and the parameter (y), one panel per support variant.

    Each cell is one speed of one sweep, a rectangle coloured by regime that spans its speed step
    (half way to each neighbour: no gaps, at any number of speeds; a thin white edge between
    speeds) and 0.8 of a parameter row;
    unsettled speeds (no steady state at the transient's cap) light grey, diverged speeds
    hatched magenta with a cross, backward whirl (``whirl_direction < -0.5``) a black ring. The
    legend lies below the panels, its swatches at the legend's own size.
    """
    from matplotlib.patches import Patch

    plt = _plt()
    names = list(dict.fromkeys(variants))
    fig, axes = plt.subplots(len(names), 1, figsize=(10, 2.2 + 1.6 * len(names)), sharex=True, squeeze=False)
    node, spool = spec["node"], spec["spool"]
    levels = sorted(set(values))
    handles = {}
    for ax, name in zip(axes[:, 0], names):
        for ds, value, variant in zip(datasets, values, variants):
            if variant == name:
                _map_row(ax, ds.isel(branch=0), node, spool, levels.index(value), handles)
        ax.set_yticks(range(len(levels)), [f"{v:.3g}" for v in levels])
        ax.set_ylim(-0.6, len(levels) - 0.4)
        ax.set_ylabel(spec["parameter"]["label"], fontsize=8)
        ax.set_title(f"{name} supports", fontsize=9)
        ax.grid(alpha=0.3, axis="x")
    axes[-1, 0].set_xlabel(f"{spool} speed (rpm)")
    proxies = [Patch(**style) if kind == "cell" else plt.Line2D([], [], ls="none", **style)
               for kind, style in handles.values()]
    fig.legend(proxies, list(handles), loc="lower center", fontsize=7, ncol=min(6, max(1, len(handles))),
               frameon=False)
    fig.suptitle(f"{spec['description']} (node {node})", fontsize=10)
    rows = -(-len(handles) // 6)
    fig.tight_layout(rect=(0, 0.035 + 0.03 * rows, 1, 1))
    return fig


def cell_edges(speed: np.ndarray) -> np.ndarray:
    """The edges of cells centred on ``speed`` (sorted): half way between neighbours, the ends a
    half step out (one speed: a cell 1 % of its value wide)."""
    speed = np.asarray(speed, float)
    if len(speed) == 1:
        half = 0.005 * abs(speed[0]) or 0.5
        return np.array([speed[0] - half, speed[0] + half])
    mid = 0.5 * (speed[1:] + speed[:-1])
    return np.concatenate([[speed[0] - (mid[0] - speed[0])], mid, [speed[-1] + (speed[-1] - mid[-1])]])


def _map_row(ax, sel, node: int, spool: str, row: int, handles: dict) -> None:
    """One sweep's cells of a parameter map at height ``row``; ``handles`` collects each kind's
    legend style once (label -> ("cell" | "mark", style))."""
    from ..analysis.regimes import REGIMES

    speed = sel[f"rpm_{spool}"].values
    order = np.argsort(speed)
    speed = speed[order]
    labels = np.array([REGIMES[int(c)] for c in sel["regime_code"].sel(node=node).values])[order]
    labels = np.where(unsettled(sel)[order], "unsettled", labels)  # no steady state: no regime of it either
    edges = cell_edges(speed)
    for lab in dict.fromkeys(labels):
        at = np.nonzero(labels == lab)[0]
        style = (dict(facecolor="m", edgecolor="m", hatch="xx", alpha=0.5) if lab == "diverged" else
                 dict(facecolor="0.8" if lab == "unsettled" else REGIME_COLOURS.get(lab, "k"), edgecolor="w",
                      linewidth=0.4))
        ax.bar(edges[at], 0.8, width=edges[at + 1] - edges[at], bottom=row - 0.4, align="edge", label=lab, **style)
        handles.setdefault(lab, ("cell", style))
        if lab == "diverged":
            ax.plot(speed[at], np.full(len(at), row), "x", color="m", ms=7, mew=1.5)
    if "whirl_direction" in sel:
        back = sel["whirl_direction"].sel(node=node).values[order] < -0.5
        if back.any():
            style = dict(marker="o", mfc="none", mec="k", ms=8, mew=1.0)
            ax.plot(speed[back], np.full(back.sum(), row), ls="none", label="backward whirl", **style)
            handles.setdefault("backward whirl", ("mark", style))
