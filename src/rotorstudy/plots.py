"""Figures from result datasets (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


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
    fig.suptitle(f"{ds.attrs.get('case_name', '')}: node {node}, rotor1 {ds.attrs.get('reference_rpm', 0):.0f} rpm")
    fig.tight_layout()
    return fig
