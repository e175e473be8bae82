"""Linear-model products of the paper's Section 3: Table 3, mode shapes, Campbell diagram."""
from __future__ import annotations


import numpy as np

from .engine import assemble, campbell, load_engine, modal_analysis, spool_speeds
from .engine.kinematics import reference_spool
from .engine.modal import RPM, default_max_rpm
from .io import write_csv
from .plots import save

#: Table 3 of the paper: (mode, proposed model Hz, 3D model Hz)
PAPER_TABLE3 = [(1, 140.73, 148.38), (2, 210.79, 219.53), (3, 270.12, 261.47)]


def linear_assembly(engine_path):
    """The engine's linear model of Section 3: bearings as linear links, standstill."""
    return assemble(load_engine(engine_path), bearings_linear=True)


def table3_rows(engine_path) -> list:
    """Rows of Table 3 with rotorstudy's frequencies and the error against the paper's model."""
    modes = modal_analysis(linear_assembly(engine_path), {}, damped=False)
    ours = modes.distinct()
    rows = []
    for (mode, paper, paper3d), f in zip(PAPER_TABLE3, ours):
        rows.append(dict(mode=mode, paper_model_hz=paper, paper_3d_model_hz=paper3d,
                         rotorstudy_hz=round(float(f), 3),
                         error_vs_paper_model_percent=round(100.0 * (f / paper - 1.0), 4)))
    return rows


def write_table3(engine_path, out_csv) -> list:
    rows = table3_rows(engine_path)
    write_csv(out_csv, rows, list(rows[0]), [
        "Table 3: first three natural frequencies of the linear model (Hz); supports 1, 5 at 1e8 N/m,",
        "the others 2.5e7 N/m, bearings as rigid links, standstill, undamped. error = rotorstudy/paper - 1."])
    return rows


def plot_mode_shapes(engine_path, out_png, n_modes: int = 3) -> None:
    """First mode shapes along the engine axis (lateral x displacement), rotors vs stators."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    asm = linear_assembly(engine_path)
    engine = asm.engine
    modes = modal_analysis(asm, {}, damped=False)
    freqs = modes.distinct()[:n_modes]
    # one real shape per distinct frequency (the x/y pair is degenerate at standstill)
    shapes = []
    for f in freqs:
        k = int(np.argmin(np.abs(modes.frequency_hz - f)))
        shapes.append(modes.shapes[:, k])
    ix = np.array([i for i, k in enumerate(asm.dofs.keys) if k[1] == "x"])
    fig, axes = plt.subplots(n_modes, 1, figsize=(8, 2.6 * n_modes), sharex=True)
    for ax, f, shape in zip(np.atleast_1d(axes), freqs, shapes):
        xs = shape[ix]
        # rotate the complex shape so that its largest entry is real
        phase = np.angle(xs[np.argmax(np.abs(xs))])
        real = np.real(shape * np.exp(-1j * phase))
        real /= np.max(np.abs(real[ix])) or 1.0
        for comp in engine.components:
            idx = asm.dofs.indices([(n, "x") for n in comp.nodes])
            kind = "rotor" if comp.spool else "stator"
            ax.plot(comp.z, real[idx], marker="o", ms=3, lw=2.0 if comp.spool else 1.2,
                    ls="-" if comp.spool else "--", label=f"{comp.name} ({kind})")
        for p in engine.point_masses:
            i = asm.dofs.index(p.node, "x")
            ax.plot([engine.node_z[p.node]], [real[i]], "k^", ms=5)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel("normalised x")
        ax.set_title(f"mode at {f:.2f} Hz")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7, ncol=3, loc="best")
    np.atleast_1d(axes)[-1].set_xlabel("axial position z (m)  [triangles: bearing outer rings]")
    fig.suptitle("Linear model mode shapes (cf. paper Fig. 7)")
    fig.tight_layout()
    save(fig, out_png)


def plot_campbell(engine_path, out_png, rpm_max: float | None = None, n: int = 61, n_modes: int = 8,
                  speed_ratio: float | None = None, sfds: bool = False) -> list:
    """Campbell diagram of the linear model (bearings as their linear springs; ``sfds``: the
    squeeze-film dampers linearised about the centred ring) from standstill to ``rpm_max``
    (default: :func:`~rotorstudy.engine.modal.default_max_rpm`); returns the critical speeds
    (crossings with modes the spool drives; the others are drawn as open circles)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    asm = linear_assembly(engine_path)
    if rpm_max is None:
        rpm_max = default_max_rpm(asm, n_modes, speed_ratio)
    rpm = np.linspace(0.0, rpm_max, n)
    cd = campbell(asm, rpm, n_modes=n_modes, speed_ratio=speed_ratio, sfds=sfds)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for k in range(n_modes):
        fw = np.array([w == "forward" for w in cd.whirl[:, k]])
        ax.plot(rpm, cd.frequency_hz[:, k], color="0.3", lw=1.0)
        ax.plot(rpm[fw], cd.frequency_hz[fw, k], "o", color="tab:red", ms=2.5)
        ax.plot(rpm[~fw], cd.frequency_hz[~fw, k], "o", color="tab:blue", ms=2.5)
    engine = asm.engine
    for s, om in spool_speeds(engine, 1.0, speed_ratio).items():
        ax.plot(rpm, rpm * om / RPM / 60.0, lw=1.5, ls="--", label=f"1x {s}")
    for rows, style, label in ((cd.critical, dict(marker="x", color="k", ls="none", ms=7),
                                "critical speed (a mode the spool's unbalance drives)"),
                               (cd.undriven, dict(marker="o", mfc="none", mec="0.45", ls="none", ms=7),
                                "crossing of a mode the spool does not drive")):
        if rows:
            ax.plot([c["rpm"] for c in rows], [c["frequency_hz"] for c in rows], label=label, **style)
    ax.plot([], [], "o", color="tab:red", ms=3, label="forward whirl")
    ax.plot([], [], "o", color="tab:blue", ms=3, label="backward whirl")
    ax.set_xlabel(f"{reference_spool(engine)} (reference spool) speed (rpm)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_ylim(0, 1.1 * cd.frequency_hz.max())
    ax.set_title("Campbell diagram, linear model" + (" with the SFDs linearised (centred)" if sfds else ""))
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, out_png)
    return cd.critical


def write_critical_speeds(critical: list, path) -> None:
    write_csv(path, critical, ["spool", "mode", "rpm", "spool_rpm", "frequency_hz", "whirl", "damping_ratio",
                               "participation"],
              ["critical speeds of the linear model: 1x line of each spool crossing a mode it drives (Campbell);",
               "participation: the mode's share of a forward load on the spool's nodes, relative to the most-driven",
               "mode's (crossings below 1e-4 are not critical speeds and are left out)"])
