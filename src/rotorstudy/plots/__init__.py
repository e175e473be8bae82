"""Figures from result datasets (matplotlib, Agg backend), one module per kind of result:
``sweeps`` (bifurcation diagrams, response, waterfall, parameter maps), ``branches`` (periodic
branches), ``machine`` (the engine drawn to scale, critical modes, the reconstruction search),
``cases`` (an operating point, VC spectra, SFD steps); every figure function is importable from here."""
from __future__ import annotations

from .output import save
from .sweeps import REGIME_COLOURS, bifurcation_figure, response_figure, waterfall_figure, parameter_map_figure
from .branches import BIFURCATION_COLOURS, _branch_along_speed, _draw_branch, ORBITLESS_BANDS, _mark_orbitless, _mark_bifurcations, periodic_branch_figure, orbits_over_bifurcation_figure
from .machine import _outer_radius, _translational_mass, engine_geometry_figure, critical_modes_figure, search_figure
from .cases import operating_point_figure, vc_spectra_figure, sfd_step_figure

__all__ = ["save", "REGIME_COLOURS", "bifurcation_figure", "response_figure", "waterfall_figure", "parameter_map_figure",
           "BIFURCATION_COLOURS", "ORBITLESS_BANDS", "periodic_branch_figure", "orbits_over_bifurcation_figure",
           "engine_geometry_figure", "critical_modes_figure", "search_figure", "operating_point_figure",
           "vc_spectra_figure", "sfd_step_figure", "_outer_radius", "_translational_mass", "_branch_along_speed",
           "_draw_branch", "_mark_orbitless", "_mark_bifurcations"]
