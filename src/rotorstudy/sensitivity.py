"""Which reconstructed choice drives which conclusion: Morris elementary-effects screening.

The design and the indices are SALib's (``SALib.sample.morris``, ``SALib.analyze.morris``); this
module is the problem apart from the algorithm: the factors of a reconstruction search (on the
log scale of their bounds) and the ensemble's damping ranges, the design's points turned back into
factors, and the indices of any measured number over them. A screening of the paper's engine
needs ``trajectories x (factors + 1)`` engines, each a whole coarse study (about 5 minutes on two
cores): 10 trajectories over the 13 search factors and 3 damping ranges are 170 engines, a
cluster's job (the workflow's SLURM profile), not this machine's; here it is tested on a toy whose
elementary effects are known in closed form.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MorrisOptions:
    """The Morris design, checked once.

    Parameters
    ----------
    trajectories : int
        Trajectories ``r`` (each ``k + 1`` points for ``k`` factors), >= 2.
    levels : int
        Grid levels ``p`` per factor (even, >= 4: the step is ``p / (2 (p - 1))`` of the range).
    seed : int
        Seed of the design and of the indices' bootstrap.
    """

    trajectories: int = 10
    levels: int = 4
    seed: int = 1

    def __post_init__(self):
        if self.trajectories < 2:
            raise ValueError(f"morris.trajectories: {self.trajectories!r}; allowed: >= 2")
        if self.levels < 4 or self.levels % 2:
            raise ValueError(f"morris.levels: {self.levels!r}; allowed: an even number >= 4")

    def runs(self, factors: int) -> int:
        """How many evaluations (engines) the design needs for ``factors`` factors."""
        return self.trajectories * (factors + 1)


@dataclass(frozen=True)
class Factor:
    """A screened factor: its name, bounds and whether it varies on a log scale."""

    name: str
    lower: float
    upper: float
    log: bool = False


def search_factors(space, damping: tuple = ()) -> tuple:
    """The factors of a reconstruction search (log scale, within their bounds) and of the
    ensemble's damping ranges (linear, within their sources' ranges)."""
    out = [Factor(p.name, p.lower, p.upper, True) for p in space.parameters]
    out += [Factor(r.name, r.lower, r.upper, False) for r in damping]
    return tuple(out)


def problem(factors: tuple) -> dict:
    """SALib's problem of ``factors`` (bounds on the log scale where a factor is logarithmic)."""
    return {"num_vars": len(factors), "names": [f.name for f in factors],
            "bounds": [[math.log(f.lower), math.log(f.upper)] if f.log else [f.lower, f.upper] for f in factors]}


def design(factors: tuple, options: MorrisOptions) -> np.ndarray:
    """The Morris design: ``options.runs(len(factors))`` points, one row each (problem scale)."""
    from SALib.sample import morris as morris_sample

    return morris_sample.sample(problem(factors), N=options.trajectories, num_levels=options.levels,
                                seed=options.seed)


def values(factors: tuple, x: np.ndarray) -> dict:
    """A design point as the factors' values (``exp`` of the log-scale ones)."""
    return {f.name: float(math.exp(v)) if f.log else float(v) for f, v in zip(factors, x)}


def indices(factors: tuple, x: np.ndarray, y: np.ndarray, options: MorrisOptions) -> list:
    """Morris indices of the measured numbers ``y`` (one per design point) over ``factors``.

    Returns rows (dicts): ``factor``, ``mu_star`` (mean absolute elementary effect: SALib steps
    in fractions of each factor's range, so it is the change of ``y`` across the factor's whole
    screened range, on its log scale for a log factor), its bootstrap 95 % half-width
    ``mu_star_conf``, ``mu`` (signed mean) and ``sigma`` (spread: nonlinearity or interaction),
    largest ``mu_star`` first.
    """
    from SALib.analyze import morris as morris_analyze

    y = np.asarray(y, float)
    if len(y) != len(x) or not np.all(np.isfinite(y)):
        raise ValueError(f"indices: {len(y)} measured numbers for {len(x)} design points, "
                         f"{int(np.sum(~np.isfinite(y)))} not finite; allowed: one finite number per point")
    res = morris_analyze.analyze(problem(factors), np.asarray(x, float), y, num_levels=options.levels,
                                 seed=options.seed, print_to_console=False)
    rows = [dict(factor=f.name, mu_star=float(res["mu_star"][i]), mu_star_conf=float(res["mu_star_conf"][i]),
                 mu=float(res["mu"][i]), sigma=float(res["sigma"][i])) for i, f in enumerate(factors)]
    return sorted(rows, key=lambda r: -r["mu_star"])


def ensemble_factors(ensemble) -> tuple:
    """The screened factors of a Morris ensemble file (its ``morris.bounds``, in order): the
    search's parameters on their log scale, the damping ranges linear."""
    space = ensemble.search_space()
    kinds = {f.name: f.log for f in search_factors(space, ensemble.damping)}
    missing = [n for n in ensemble.morris["bounds"] if n not in kinds]
    if missing:
        raise ValueError(f"{ensemble.path}: morris.bounds: {missing} are neither search parameters nor damping "
                         f"ranges; allowed: {', '.join(kinds)}")
    return tuple(Factor(n, float(lo), float(hi), kinds[n]) for n, (lo, hi) in ensemble.morris["bounds"].items())


def member_points(factors: tuple, members) -> np.ndarray:
    """The design points (problem scale) of members, from their factor and damping values."""
    rows = []
    for m in members:
        v = {**m.factors, **m.damping}
        rows.append([math.log(v[f.name]) if f.log else v[f.name] for f in factors])
    return np.array(rows)


def sensitivity_rows(factors: tuple, x: np.ndarray, numbers: list, options: MorrisOptions) -> list:
    """Per claim and measured number, the Morris indices over the factors.

    ``numbers``: per design point (in the design's order), ``claim id -> {name: value}`` (the
    ``numbers`` of its conclusions table). A number missing or not finite at some point is left
    out (a screening needs every point), with a row saying so.
    """
    rows = []
    first = numbers[0]
    for claim, nums in first.items():
        for name in nums:
            y = np.array([float(p.get(claim, {}).get(name, np.nan)) for p in numbers])
            if not np.all(np.isfinite(y)):
                rows.append(dict(claim=claim, number=name, factor="", mu_star=np.nan, mu_star_conf=np.nan, mu=np.nan,
                                 sigma=np.nan, note=f"{int(np.sum(~np.isfinite(y)))} of {len(y)} points without it"))
                continue
            for r in indices(factors, x, y, options):
                rows.append(dict(claim=claim, number=name, **r, note=""))
    return rows
