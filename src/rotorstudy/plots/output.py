"""What every figure module shares: pyplot on the Agg backend, and saving a figure atomically."""
from __future__ import annotations

from pathlib import Path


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
