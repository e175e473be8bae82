"""Figures from result datasets (matplotlib, Agg backend), one module per kind of result:
``sweeps`` (bifurcation diagrams, response, waterfall, parameter maps), ``branches`` (periodic
branches), ``machine`` (the engine drawn to scale, critical modes, the reconstruction search),
``cases`` (an operating point, VC spectra, SFD steps); every figure function is importable from here."""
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


from .sweeps import REGIME_COLOURS, bifurcation_figure, response_figure, waterfall_figure, parameter_map_figure  # noqa: E402
from .branches import BIFURCATION_COLOURS, _branch_along_speed, _draw_branch, ORBITLESS_BANDS, _mark_orbitless, _mark_bifurcations, periodic_branch_figure, orbits_over_bifurcation_figure  # noqa: E402
from .machine import _outer_radius, _translational_mass, engine_geometry_figure, critical_modes_figure, search_figure  # noqa: E402
from .cases import operating_point_figure, vc_spectra_figure, sfd_step_figure  # noqa: E402

__all__ = ["save", "REGIME_COLOURS", "bifurcation_figure", "response_figure", "waterfall_figure", "parameter_map_figure",
           "BIFURCATION_COLOURS", "ORBITLESS_BANDS", "periodic_branch_figure", "orbits_over_bifurcation_figure",
           "engine_geometry_figure", "critical_modes_figure", "search_figure", "operating_point_figure",
           "vc_spectra_figure", "sfd_step_figure", "_outer_radius", "_translational_mass", "_branch_along_speed",
           "_draw_branch", "_mark_orbitless", "_mark_bifurcations"]
