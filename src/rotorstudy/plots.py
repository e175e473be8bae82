"""Figures from result datasets (matplotlib, Agg backend)."""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from .io import reference_spool, unsettled


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path, pdf: bool = False) -> None:
    """Save atomically as PNG (and PDF beside it when asked)."""
    plt = _plt()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".tmp" + path.suffix)
    fig.savefig(tmp, dpi=130)
    if pdf:
        fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)
    tmp.replace(path)


def operating_point_figure(ds, node: int, direction: str = "y"):
    """Time trace, orbit, Poincare section and spectrum of one node."""
    plt = _plt()
    sel = ds.sel(node=node)
    um = 1e6
    t = ds["time"].values
    x = sel["displacement"].sel(direction="x").values * um
    y = sel["displacement"].sel(direction="y").values * um
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
    d = y if direction == "y" else x
    ax[0, 0].plot(t - t[0], d, lw=0.7)
    ax[0, 0].set_xlabel("time from start of record (s)")
    ax[0, 0].set_ylabel(f"{direction} (um)")
    ax[0, 0].set_title("time history")
    ax[0, 1].plot(x, y, lw=0.5)
    ax[0, 1].set_xlabel("x (um)")
    ax[0, 1].set_ylabel("y (um)")
    ax[0, 1].set_title("orbit")
    ax[0, 1].set_aspect("equal", adjustable="datalim")
    for name in ds.data_vars:
        if name.startswith("poincare_"):
            spool = name[len("poincare_"):]
            p = ds[name].sel(node=node)
            ax[1, 0].plot(p.sel(direction="x") * um, p.sel(direction="y") * um, ".", ms=4, label=f"per rev of {spool}")
    ax[1, 0].set_xlabel("x (um)")
    ax[1, 0].set_ylabel("y (um)")
    ax[1, 0].set_title("Poincare sections")
    ax[1, 0].legend(fontsize=8)
    f = ds["frequency"].values
    a = sel["spectrum"].sel(direction=direction).values * um
    ax[1, 1].semilogy(f, np.maximum(a, 1e-9), lw=0.7)
    ax[1, 1].set_xlabel("frequency (Hz)")
    ax[1, 1].set_ylabel(f"{direction} amplitude (um)")
    ax[1, 1].set_title("spectrum")
    for a_ in ax.flat:
        a_.grid(alpha=0.3)
    fig.suptitle(f"{ds.attrs.get('case_name', '')}: node {node}, {reference_spool(ds)} {ds.attrs.get('reference_rpm', 0):.0f} rpm")
    fig.tight_layout()
    return fig


def vc_spectra_figure(ds, nodes, rotor: str, fig_name: str):
    """Spectra of y at the given nodes with the VC frequencies B_n f_r and harmonics marked (Figs 8, 9);
    the VC orders of each spool's bearings are the dataset's (``vc_orders``)."""
    import json

    plt = _plt()
    spool_rpm = json.loads(ds.attrs["spool_rpm"])
    fr = spool_rpm[rotor] / 60.0
    orders = json.loads(ds.attrs["vc_orders"])[rotor]
    fig, axes = plt.subplots(len(nodes), 1, figsize=(8, 2.3 * len(nodes) + 0.6), sharex=True)
    f = ds["frequency"].values
    fmax = 4.5 * max(orders, default=5.0) * fr  # no rolling bearing on the spool: up to 22.5x
    keep = f <= fmax
    for ax, node in zip(np.atleast_1d(axes), nodes):
        a = ds["spectrum"].sel(node=node, direction="y").values * 1e6
        ax.semilogy(f[keep], np.maximum(a[keep], 1e-8), lw=0.8, color="k")
        for bn in orders:
            for h in range(1, 5):
                ax.axvline(h * bn * fr, color="tab:red", lw=0.8, ls="--", alpha=0.8)
            ax.annotate(f"f_vc = {bn:g} x {fr:.1f} Hz", (bn * fr, ax.get_ylim()[1]), fontsize=7, color="tab:red",
                        xytext=(3, -10), textcoords="offset points")
        ax.axvline(fr, color="tab:blue", lw=0.8, ls=":")
        ax.set_ylabel("y amplitude (um)")
        ax.set_title(f"node {node}", fontsize=9)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel("frequency (Hz)  [red dashed: VC frequency and harmonics; blue: 1x]")
    rpms = ", ".join(f"{k} {v:.0f} rpm" for k, v in spool_rpm.items())
    fig.suptitle(f"{fig_name}: frequency response in y of {rotor} ({rpms})")
    fig.tight_layout()
    return fig


REGIME_COLOURS = {"period-1": "k", "period-2": "tab:blue", "period-3": "tab:cyan", "period-4": "tab:green",
                  "period-5": "tab:olive", "period-6": "tab:olive", "period-7": "tab:olive", "period-8": "tab:olive",
                  "quasi-periodic": "tab:orange", "chaotic": "tab:red", "diverged": "m"}


def bifurcation_figure(ds, node: int, spool: str, fig_name: str, description: str, section: str = "common"):
    """Poincare displacement against the rotor's own speed, coloured by the measured regime.

    With run-up and run-down branches, the run-down points are drawn hollow.
    Speeds whose transient reached its cap without a verdict (``verdict``
    unsettled) are drawn grey, with a cross along the top edge; diverged speeds
    as crosses on the speed axis.
    """
    from .analysis.regimes import REGIMES

    plt = _plt()
    var = "poincare_common" if section == "common" and "poincare_common" in ds else f"poincare_{spool}"
    fig, ax = plt.subplots(figsize=(9.5, 5.2))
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
                    transform=ax.get_xaxis_transform(), label=None)
    ax.set_xlabel(f"{spool} speed (rpm)")
    ax.set_ylabel(f"node {node} y at the Poincare section (um)")
    what = "common period of the spools" if var == "poincare_common" else f"revolution of {spool}"
    branches = " (filled: run-up, hollow: run-down)" if len(ds["branch"]) > 1 else ""
    t_f = float(ds.attrs.get("forcing_period_revolutions", float("nan")))
    period = f"forcing period {t_f:g} {reference_spool(ds)} revolutions" if np.isfinite(t_f) else "no forcing period"
    ax.set_title(f"{fig_name}: {spool}, node {node} ({description})\nsection once per {what}; "
                 f"colour: regime of the motion with a verdict ({period}){branches}", fontsize=9)
    ax.grid(alpha=0.3)
    order = [r for r in REGIMES if r in seen] + (["unsettled"] if "unsettled" in seen else [])
    handles, labels = ax.get_legend_handles_labels()
    by = dict(zip(labels, handles))
    ax.legend([by[r] for r in order if r in by], [r for r in order if r in by], fontsize=7, markerscale=3,
              loc="best", ncol=2)
    fig.tight_layout()
    return fig


def response_figure(ds, study: str, description: str):
    """Peak-to-peak x and y of every recorded node against the reference spool's speed (one
    panel per node; run-down dashed), unsettled speeds marked, diverged speeds as gaps."""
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
                ax.plot(speed, pp, style, color=col, lw=1.0, label=f"{d}" + (" (run-down)" if style == "--" else ""))
            loose = unsettled(ds.sel(branch=b))
            pp = ds["peak_to_peak"].sel(branch=b, node=node, direction="y").values * 1e6
            ax.plot(speed[loose], pp[loose], "x", color="0.4", ms=4, label="unsettled" if loose.any() else None)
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


BIFURCATION_COLOURS = {"period-doubling": "tab:red", "fold": "tab:green", "Neimark-Sacker": "tab:purple"}


def _branch_along_speed(branch, sweep, spool):
    """``(per, speed, converged, stable)`` of a periodic branch: the spool's rpm per reference rpm,
    the orbits' speeds of that spool, and masks of the converged and the stable orbits."""
    from .io import spool_speed_per_rpm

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


def sfd_step_figure(runs: dict, sfd: dict, step: str, node: int, target: str, rpm: float, why: str = ""):
    """Steady response of a node for the variants of one SFD step and without oil film
    (``why``: where the evaluation speed ``rpm`` of the reference spool comes from)."""
    plt = _plt()
    spec = sfd["steps"][step]
    units = {"clearance": ("C", 1e3, "mm"), "mu": ("mu", 1.0, "Pa s"), "length": ("L", 1e3, "mm"),
             "radius": ("R", 1e3, "mm")}
    sym, scale, unit = units[spec["key"]]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))

    def draw(ds, label, style):
        y = ds["displacement"].sel(node=node, direction="y").values * 1e6
        x = ds["displacement"].sel(node=node, direction="x").values * 1e6
        t = ds["time"].values
        n = min(len(t), int(6 * ds.attrs["steps_per_revolution"]))
        ax[0].plot((t[-n:] - t[-n]) * 1e3, y[-n:], style, lw=1.0, label=label)
        ax[1].plot(x[-n:], y[-n:], style, lw=0.8)

    draw(runs["none"], "no oil film", "k--")
    for i, val in enumerate(spec["values"]):
        draw(runs[f"{step}{i}"], f"{sym} = {val * scale:g} {unit}", "-")
    ax[0].set_xlabel("time (ms, last 6 revolutions)")
    ax[0].set_ylabel(f"node {node} y (um)")
    ax[1].set_xlabel("x (um)")
    ax[1].set_ylabel("y (um)")
    ax[1].set_aspect("equal", adjustable="datalim")
    ax[0].legend(fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    fixed = ", ".join(f"{k} = {v:g}" for k, v in spec["fixed"].items())
    ref = reference_spool(next(iter(runs.values())))
    fig.suptitle(f"steady response of node {node} ({target}) at {ref} {rpm:.0f} rpm"
                 + (f", {why}" if why else "") + f"\nstep {step}, varying {sym} ({fixed}, SI)", fontsize=9.5)
    fig.tight_layout()
    return fig


def critical_modes_figure(shapes: list):
    """The critical modes along the engine (:func:`rotorstudy.modal_energy.mode_shape`): the
    forward-whirl amplitude of every component's nodes against axial position, the outer rings
    and other point masses as markers; one panel per critical speed."""
    plt = _plt()
    fig, axes = plt.subplots(len(shapes), 1, figsize=(10, 3.2 * len(shapes)), squeeze=False)
    for ax, (title, shape) in zip(axes[:, 0], shapes):
        for name, (z, amp) in shape.items():
            if len(z) > 1:
                ax.plot(z * 1e3, amp, "-o", ms=3, lw=1.2, label=name)
        pz = [(name, z[0], a[0]) for name, (z, a) in shape.items() if len(z) == 1 and np.isfinite(z[0])]
        if pz:
            ax.plot([p[1] * 1e3 for p in pz], [p[2] for p in pz], "k^", ms=5, label="point masses (rings, ...)")
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("forward whirl amplitude\n(relative)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("axial position z (mm)")
    fig.tight_layout()
    return fig


def search_figure(record, mode_rows: list):
    """The reconstruction search's record (:func:`rotorstudy.reconstruction.search_dataset`): each critical speed's error against the largest Table 3
    error of every evaluated buildable design (the tolerance box shaded), and, for the designs that
    meet Table 3, the mount share of the mode each critical speed is against its error."""
    plt = _plt()
    targets = record["target_critical_speed"].values
    tf, tc = float(record.attrs["frequency_tolerance"]), float(record.attrs["critical_speed_tolerance"])
    ok = (record["short_of_buildable"].values <= 0) & np.isfinite(record["score"].values)
    t3 = 100 * np.max(np.abs(record["frequency"].values / record["target_frequency"].values - 1), axis=1)
    crit = 100 * (record["critical_speed"].values / targets - 1)
    fig, axes = plt.subplots(2, len(targets), figsize=(5.2 * len(targets), 8.2), squeeze=False)
    for j in range(len(targets)):
        ax = axes[0, j]
        ax.axvspan(-100 * tc, 100 * tc, color="g", alpha=0.08)
        ax.axhspan(0, 100 * tf, color="g", alpha=0.08)
        ax.plot(crit[ok, j], t3[ok], ".", ms=2, color="0.4", label=f"{int(ok.sum())} buildable designs")
        best = int(np.nanargmin(record["score"].values))
        ax.plot(crit[best, j], t3[best], "r*", ms=10, label="best score")
        ax.set_yscale("log")
        ax.set_xlabel(f"critical speed {j + 1} error (%), target {targets[j]:.0f} rpm")
        ax.set_ylabel("largest Table 3 error (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax = axes[1, j]
        rows = [r for r in mode_rows if r["target"] == j]
        ax.axvspan(-100 * tc, 100 * tc, color="g", alpha=0.08)
        if rows:
            sc = ax.scatter([r["critical_error_percent"] for r in rows], [r["mount_strain_share"] for r in rows],
                            c=[r["mode_frequency_hz"] for r in rows], s=10, cmap="viridis")
            fig.colorbar(sc, ax=ax, label="mode frequency (Hz)")
            node = rows[0]["node"]
            ax.set_title(f"node {node}: the designs within Table 3's tolerance ({len(rows)})", fontsize=9)
        ax.set_xlabel(f"critical speed {j + 1} error (%)")
        ax.set_ylabel("strain share of the mounts in its mode")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    fig.suptitle(f"reconstruction search: {record.sizes['design']} designs ({record.attrs.get('search_file', '')})",
                 fontsize=10)
    fig.tight_layout()
    return fig


def _outer_radius(engine, node: int) -> float:
    """Outer radius (m) of the beam at a node: the larger of its neighbouring elements'."""
    comp = engine.node_component.get(node)
    if comp is None:
        return 0.0
    i = comp.nodes.index(node)
    els = [comp.elements[e] for e in (i - 1, i) if 0 <= e < len(comp.elements)]
    return max(el.od for el in els) / 2.0


def _translational_mass(element) -> float:
    """The mass (kg) an element's mass matrix gives a rigid translation along x."""
    u = np.array([1.0 if d == "x" else 0.0 for _, d in element.dofs])
    return float(u @ element.M() @ u)


def engine_geometry_figure(engine, rho_disk: float = 8240.0):
    """Both rotors, the housings and the casing in axial section, drawn to scale.

    Beams are drawn as their wall (outer to inner radius) above and below the
    axis; a disk as a rectangle of the radius of a uniform thin disk with its
    polar inertia, ``r = sqrt(2 Ip / m)``, and the thickness that gives its
    mass at ``rho_disk`` (kg/m^3); a bearing as its inner ring (journal to
    inner raceway) and its rolling elements (to the outer raceway); an SFD as
    a bar over it; springs (squirrel cages, struts, mounts) as lines between
    the nodes they join; ground as hatching. The title gives each rotor's
    shaft and disk masses as the model has them (its mass matrices).
    """
    from matplotlib.patches import Rectangle

    plt = _plt()
    fig, ax = plt.subplots(figsize=(12, 6.2))
    mm = 1e3
    colours = {}
    palette = ["tab:blue", "tab:red", "tab:green", "tab:purple"]
    for c in engine.components:
        if c.spool is not None:
            colours[c.name] = palette[len(colours) % len(palette)]
    for c in engine.components:
        col = colours.get(c.name, "0.55")
        for k, el in enumerate(c.elements):
            z0, z1 = c.z[k] * mm, c.z[k + 1] * mm
            ro, ri = el.od / 2 * mm, el.id_ / 2 * mm
            for sign in (1, -1):
                lo = ri if sign > 0 else -ro
                ax.add_patch(Rectangle((z0, lo), z1 - z0, ro - ri, facecolor=col, edgecolor="k", lw=0.3,
                                       alpha=0.85 if c.spool else 0.45))
        ax.plot([], [], "s", color=col, alpha=0.85 if c.spool else 0.45,
                label=f"{c.name} ({'spool ' + c.spool if c.spool else 'static'})")
    for d in engine.disks:
        z = engine.node_z[d.node] * mm
        r = np.sqrt(2 * d.Ip / d.mass)
        h = d.mass / (rho_disk * np.pi * r * r)
        r0 = _outer_radius(engine, d.node)
        col = colours.get(engine.node_component[d.node].name, "0.4")
        for sign in (1, -1):
            lo = r0 * mm if sign > 0 else -r * mm
            ax.add_patch(Rectangle((z - h / 2 * mm, lo), h * mm, (r - r0) * mm, facecolor=col, edgecolor="k",
                                   lw=0.4, hatch="//", alpha=0.6))
        ax.annotate(f"{d.node}", (z, r * mm), xytext=(0, 3), textcoords="offset points", ha="center", fontsize=7)
    ring_r = {}
    for b in engine.bearings:
        z = engine.node_z[b.rotor] * mm
        ring_r[b.ring] = b.r_outer
        seat = _outer_radius(engine, b.rotor)  # the inner ring sits on the journal (the loader: seat <= r_inner)
        for sign in (1, -1):
            # the inner ring from the journal to its raceway, then the rolling elements to the outer raceway
            for r0, r1, colour in ((seat, b.r_inner, "khaki"), (b.r_inner, b.r_outer, "gold")):
                lo = r0 * mm if sign > 0 else -r1 * mm
                ax.add_patch(Rectangle((z - 5, lo), 10, (r1 - r0) * mm, facecolor=colour, edgecolor="k",
                                       lw=0.6, zorder=3, alpha=0.9))
        ax.annotate(b.name.replace("bearing", "B"), (z, b.r_outer * mm), xytext=(0, 2), textcoords="offset points",
                    ha="center", fontsize=7)
    for f in engine.sfds:
        z = engine.node_z[f.ring] * mm
        r = ring_r.get(f.ring, f.radius)
        for sign in (1, -1):
            ax.plot([z - f.length / 2 * mm, z + f.length / 2 * mm], [sign * r * mm] * 2, color="tab:orange", lw=3.0)
    ax.plot([], [], color="tab:orange", lw=3, label="SFD (oil film)")
    ax.plot([], [], "s", color="khaki", mec="k", label="bearing inner ring (journal to raceway)")
    ax.plot([], [], "s", color="gold", mec="k", label="rolling elements (inner to outer raceway)")
    ax.plot([], [], "s", color="0.4", alpha=0.6, label="disk (node id), radius sqrt(2 Ip / m)")
    ground_y = -0.62 * max((el.od for c in engine.components for el in c.elements), default=0.3) * mm - 25
    for s in engine.springs:
        a, b = s.nodes
        za = engine.node_z[a] * mm
        ra = ring_r.get(a, _outer_radius(engine, a)) * mm
        if b is None:
            ax.plot([za, za], [-ra, ground_y], color="k", lw=1.0, ls=(0, (2, 1)))
            ax.plot([za - 12, za + 12], [ground_y] * 2, color="k", lw=1.5)
            for k in range(5):
                ax.plot([za - 12 + 6 * k, za - 18 + 6 * k], [ground_y, ground_y - 6], color="k", lw=0.6)
            continue
        zb = engine.node_z[b] * mm
        rb = ring_r.get(b, _outer_radius(engine, b)) * mm
        ax.plot([za, zb], [-ra, -rb], color="0.2", lw=0.9, ls=(0, (2, 1)))
    ax.plot([], [], color="0.2", lw=0.9, ls=(0, (2, 1)), label="spring (cage, strut, mount)")
    ax.axhline(0.0, color="k", lw=0.5, ls="-.")
    ax.set_xlabel("axial position z (mm)")
    ax.set_ylabel("radius (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    masses = []
    for c in engine.components:
        if c.spool is None:
            continue
        m = sum(_translational_mass(el) for el in c.elements)
        md = sum(_translational_mass(d) for d in engine.disks if d.node in c.nodes)
        masses.append(f"{c.name}: shaft {m:.1f} kg + disks {md:.1f} kg")
    ax.set_title(f"{engine.name}: drawn to scale from {Path(engine.path).name}\n" + "; ".join(masses), fontsize=9)
    ax.autoscale_view()
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="lower center", ncol=4)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def parameter_map_figure(datasets: list, values: list, variants: list, spec: dict):
    """Regime of the map's node against speed (x) and the parameter (y), one panel per support variant.

    Each cell is one speed of one sweep, coloured by regime; diverged speeds are
    magenta crosses, backward whirl (``whirl_direction < -0.5``) a black ring,
    unsettled speeds (no steady state at the transient's cap) light grey cells.
    """
    from .analysis.regimes import REGIMES

    plt = _plt()
    names = list(dict.fromkeys(variants))
    fig, axes = plt.subplots(len(names), 1, figsize=(10, 2.2 + 1.6 * len(names)), sharex=True, squeeze=False)
    node, spool = spec["node"], spec["spool"]
    levels = sorted(set(values))
    seen = set()
    for ax, name in zip(axes[:, 0], names):
        for ds, value, variant in zip(datasets, values, variants):
            if variant != name:
                continue
            sel = ds.isel(branch=0)
            speed = sel[f"rpm_{spool}"].values
            y = np.full(len(speed), levels.index(value), float)
            labels = np.array([REGIMES[int(c)] for c in sel["regime_code"].sel(node=node).values])
            loose = unsettled(sel)
            labels = np.where(loose, "unsettled", labels)  # no steady state: no regime of it either
            step = np.median(np.diff(speed)) if len(speed) > 1 else 1.0
            for lab in dict.fromkeys(labels):
                rows = labels == lab
                if lab == "diverged":
                    ax.plot(speed[rows], y[rows], "x", color="m", ms=7, mew=1.5, label=None if lab in seen else lab)
                else:
                    ax.scatter(speed[rows], y[rows], marker="s", s=(200.0 * step / (speed.max() - speed.min() + step)) ** 2 * 4,
                               color="0.8" if lab == "unsettled" else REGIME_COLOURS.get(lab, "k"),
                               label=None if lab in seen else lab)
                seen.add(lab)
            if "whirl_direction" in sel:
                back = sel["whirl_direction"].sel(node=node).values < -0.5
                if back.any():
                    ax.plot(speed[back], y[back], "o", mfc="none", mec="k", ms=8, mew=1.0,
                            label=None if "backward whirl" in seen else "backward whirl")
                    seen.add("backward whirl")
        ax.set_yticks(range(len(levels)), [f"{v:.3g}" for v in levels])
        ax.set_ylim(-0.6, len(levels) - 0.4)
        ax.set_ylabel(spec["parameter"]["label"], fontsize=8)
        ax.set_title(f"{name} supports", fontsize=9)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(f"{spool} speed (rpm)")
    handles, labels = [], []
    for a in axes[:, 0]:
        h, lab = a.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc="lower center", fontsize=7, ncol=6)
    fig.suptitle(f"{spec['description']} (node {node})", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig
