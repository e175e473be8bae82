"""Figures of single runs: an operating point, the VC spectra, an SFD parameter step."""
from __future__ import annotations

import numpy as np

from ..io import reference_spool
from .output import _plt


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
