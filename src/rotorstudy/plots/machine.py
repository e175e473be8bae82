"""Figures of the machine: the engine drawn to scale, the critical speeds' modes, the reconstruction search."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .output import _plt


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
