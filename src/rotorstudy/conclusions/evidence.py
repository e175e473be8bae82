"""What the conclusions' criteria read: a study's regimes, amplitudes and varying-compliance (VC)
content per speed, the SFD efficiency tables and the critical speeds, as plain arrays.

The criteria (:mod:`rotorstudy.conclusions.criteria`) never open a file: they read an
:class:`Evidence`, which :func:`study_evidence` and :func:`evidence_from_results` build from a
study's gathered sweeps and tables, and which a test can build by hand from a few numbers.
NumPy and xarray only: the conclusions job imports no solver.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from ..analysis.regimes import REGIMES

#: the coarse classes the criteria compare (any period-n is periodic)
CLASSES = ("periodic", "quasi-periodic", "chaotic", "diverged")


def coarse_class(label: str) -> str:
    """``periodic`` for any period-n label, else the label (quasi-periodic, chaotic, diverged)."""
    return "periodic" if label.startswith("period-") else label


@dataclass(frozen=True)
class StudyEvidence:
    """One study's run-up branch, per speed of its grid.

    Parameters
    ----------
    name : str
        The study's name in its config.
    rpm : ndarray
        Speeds of the reference spool (rotor1), rpm, increasing.
    classes : dict
        Per recorded node: the coarse class at each speed (:data:`CLASSES`).
    periods : dict
        Per recorded node: the Poincare period at each speed (forcing periods; 0: none).
    peak_to_peak : dict
        Per recorded node: the steady peak-to-peak y displacement at each speed, m (NaN where diverged).
    vc_ratio : dict
        Per recorded node: the largest spectral line at a rolling bearing's VC orders
        (:func:`vc_family`) over the largest at an unbalance order, at each speed (NaN: no bearing or
        no spectrum).
    spool_rpm : dict
        Per spool: its speed at each speed of the grid, rpm.
    """

    name: str
    rpm: np.ndarray
    classes: dict
    periods: dict
    peak_to_peak: dict
    vc_ratio: dict
    spool_rpm: dict = field(default_factory=dict)

    @property
    def nodes(self) -> tuple:
        return tuple(self.classes)

    def region(self, lo: float = -np.inf, hi: float = np.inf) -> np.ndarray:
        """The speeds with ``lo <= rpm < hi`` (reference spool), as a mask."""
        return (self.rpm >= lo) & (self.rpm < hi)

    def all_periodic(self) -> np.ndarray:
        """Where every recorded node is periodic (a diverged speed is not)."""
        return np.logical_and.reduce([self.classes[n] == "periodic" for n in self.nodes])

    def any_class(self, names) -> np.ndarray:
        """Where some recorded node's class is one of ``names``."""
        return np.logical_or.reduce([np.isin(self.classes[n], list(names)) for n in self.nodes])

    def vc_significant(self, threshold: float) -> np.ndarray:
        """Where some recorded node's VC line is at least ``threshold`` times its unbalance line."""
        return np.logical_or.reduce([np.nan_to_num(self.vc_ratio[n], nan=0.0) >= threshold for n in self.nodes])

    def grid_step(self) -> float:
        """The grid's speed step, rpm (the median spacing; 0 for one speed)."""
        return float(np.median(np.diff(self.rpm))) if len(self.rpm) > 1 else 0.0


@dataclass(frozen=True)
class FigureSpec:
    """A figure of the paper: the study it is drawn from, its node and the spool on its axis."""

    study: str
    node: int
    spool: str


@dataclass
class Evidence:
    """Everything the criteria read, keyed by the roles of :mod:`rotorstudy.conclusions.claims`.

    Parameters
    ----------
    studies : dict
        Role -> :class:`StudyEvidence` (a role the study config does not map is absent).
    figures : dict
        Figure name -> :class:`FigureSpec` with the study given as its role.
    sfd_tables : dict
        ``table6``/``table7`` -> rows of the efficiency table (``parameter``, ``value_si``,
        ``efficiency_resonance_percent``, ``paper_efficiency_percent``), run-up branch.
    critical_speeds : list
        Rows of ``critical_speeds.csv`` (``node``, ``spool``, ``paper_rpm``, ``sweep_rpm``,
        ``linearised_rpm``).
    regime_agreement : dict
        Figure -> the comparison with the paper's text (:func:`rotorstudy.comparison.compare_with_paper`).
    """

    studies: dict
    figures: dict = field(default_factory=dict)
    sfd_tables: dict = field(default_factory=dict)
    critical_speeds: list = field(default_factory=list)
    regime_agreement: dict = field(default_factory=dict)


def _line(spectrum: np.ndarray, orders: np.ndarray, wanted) -> np.ndarray:
    """The largest amplitude over the bins nearest each wanted order, per speed (NaN: none wanted)."""
    if not len(wanted):
        return np.full(spectrum.shape[0], np.nan)
    idx = [int(np.argmin(np.abs(orders - o))) for o in wanted if o <= orders[-1] + 1e-9]
    if not idx:
        return np.full(spectrum.shape[0], np.nan)
    return np.nanmax(spectrum[:, idx], axis=1)


def vc_family(ball_pass: list, unbalance: list) -> list:
    """The orders at which a rolling bearing's varying compliance shows: each ball-pass order
    ``b``, its octave ``2 b``, and its first sidebands with the rotation, ``|b - u|`` and ``b + u``
    for each unbalance order ``u`` (the VC force modulating the unbalance response), distinct."""
    out = {round(o, 9) for b in ball_pass for o in (b, 2 * b, *[abs(b - u) for u in unbalance],
                                                    *[b + u for u in unbalance])}
    return sorted(o for o in out if o > 0)


def study_evidence(ds, name: str) -> StudyEvidence:
    """A gathered sweep's run-up (first) branch as :class:`StudyEvidence`.

    The VC ratio uses the dataset's ``forcing_orders`` (the ball-pass orders of its bearings and
    the unbalance orders, :meth:`rotorstudy.solver.system.System.forcing_orders`), the VC family
    of orders they give (:func:`vc_family`) and the order spectra of y.
    """
    sel = ds.isel(branch=0)
    rpm = np.asarray(ds["rpm"].values, float)
    nodes = [int(n) for n in ds["node"].values]
    forcing = json.loads(ds.attrs.get("forcing_orders", "{}"))
    sync_orders = [o for k, o in forcing.items() if k.startswith("unbalance")]
    vc_orders = vc_family([o for k, o in forcing.items() if k.startswith("ball pass")], sync_orders)
    classes, periods, p2p, vc = {}, {}, {}, {}
    for n in nodes:
        codes = sel["regime_code"].sel(node=n).values
        classes[n] = np.array([coarse_class(REGIMES[int(c)]) for c in codes])
        periods[n] = np.asarray(sel["poincare_period"].sel(node=n).values, int)
        p2p[n] = np.asarray(sel["peak_to_peak"].sel(node=n, direction="y").values, float)
        if "spectrum" in sel and "order" in ds.coords:
            spec = np.asarray(sel["spectrum"].sel(node=n).values, float)
            orders = np.asarray(ds["order"].values, float)
            with np.errstate(invalid="ignore", divide="ignore"):
                vc[n] = _line(spec, orders, vc_orders) / _line(spec, orders, sync_orders)
        else:
            vc[n] = np.full(len(rpm), np.nan)
    spools = {v[len("rpm_"):]: np.asarray(sel[v].values, float) for v in ds.data_vars if v.startswith("rpm_")}
    return StudyEvidence(name, rpm, classes, periods, p2p, vc, spools)
