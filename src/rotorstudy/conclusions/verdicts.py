"""The pieces a criterion is made of: its typed settings, the parts it checks, and the finding.

A criterion checks one or more :class:`Part` s, each a stated comparison with the numbers it
used; the claim ``holds`` when every part holds, ``fails`` when any part fails, and is
``undecided`` when a part cannot be told (a study the config does not have, a region with too few
speeds, a table the study did not write) and none fails.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

VERDICTS = ("holds", "fails", "undecided")


@dataclass(frozen=True)
class Settings:
    """The criteria's thresholds (``config/paper_conclusions.yaml`` ``settings``, each with its
    source there), checked once.

    Parameters
    ----------
    low_speed_rpm, high_speed_rpm : float
        Rotor1 rpm bounding the low-speed region (below) and the high-speed region (above).
    share_margin : float
        A difference of two shares of speeds counts only above this, in (0, 1).
    amplitude_margin : float
        A difference of two resonance peaks' heights counts only above this relative size.
    vc_ratio : float
        A VC line occurs at a speed where it is at least this share of the unbalance line.
    min_speeds : int
        A region with fewer speeds is undecided.
    agreement : float
        The share of a figure's speeds in the paper's class for its sequence to hold.
    resonance_rpm_max : float
        The resonance peak is the largest peak-to-peak below this rotor1 rpm.
    table_points : float
        A Table 6-7 efficiency agrees within this many percentage points.
    critical_speed_tolerance : float
        A critical speed agrees within this relative error.
    route_window : int
        A route to chaos ends in chaos within this many grid speeds.
    """

    low_speed_rpm: float = 12000.0
    high_speed_rpm: float = 21000.0
    share_margin: float = 0.05
    amplitude_margin: float = 0.05
    vc_ratio: float = 0.1
    min_speeds: int = 3
    agreement: float = 0.666
    resonance_rpm_max: float = 30000.0
    table_points: float = 10.0
    critical_speed_tolerance: float = 0.03
    route_window: int = 4

    def __post_init__(self):
        checks = [("low_speed_rpm", 0 < self.low_speed_rpm <= self.high_speed_rpm, "0 < value <= high_speed_rpm"),
                  ("share_margin", 0 < self.share_margin < 1, "0 < value < 1"),
                  ("amplitude_margin", 0 < self.amplitude_margin < 1, "0 < value < 1"),
                  ("vc_ratio", self.vc_ratio > 0, "> 0"), ("min_speeds", self.min_speeds >= 1, ">= 1"),
                  ("agreement", 0 < self.agreement <= 1, "0 < value <= 1"),
                  ("resonance_rpm_max", self.resonance_rpm_max > 0, "> 0"),
                  ("table_points", self.table_points > 0, "> 0"),
                  ("critical_speed_tolerance", 0 < self.critical_speed_tolerance < 1, "0 < value < 1"),
                  ("route_window", self.route_window >= 1, ">= 1")]
        for key, ok, allowed in checks:
            if not ok:
                raise ValueError(f"settings.{key}: {getattr(self, key)!r}; allowed: {allowed}")

    @classmethod
    def from_mapping(cls, doc: dict, where: str) -> "Settings":
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(doc) - known)
        if unknown:
            raise ValueError(f"{where}: settings.{unknown[0]}: not a setting; allowed: {', '.join(sorted(known))}")
        try:
            return cls(**{k: (int(v) if k in ("min_speeds", "route_window") else float(v)) for k, v in doc.items()})
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from exc


@dataclass(frozen=True)
class Part:
    """One stated comparison of a criterion: ``holds`` True, False or None (cannot be told)."""

    text: str
    holds: bool | None
    numbers: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Finding:
    """One row of the conclusions table."""

    id: str
    source: str
    claim: str
    criterion: str
    measured: str
    verdict: str
    why: str
    numbers: dict = field(default_factory=dict)


def combine(parts: list) -> tuple:
    """``(verdict, why)`` of a criterion's parts: fails if any fails, undecided if any cannot be
    told (and none fails), holds if all hold; ``why`` names the parts that decided it."""
    failed = [p.text for p in parts if p.holds is False]
    unknown = [p.text for p in parts if p.holds is None]
    if failed:
        return "fails", "; ".join(failed)
    if unknown:
        return "undecided", "; ".join(unknown)
    return "holds", "every part holds"


def more_than(a: float, b: float, margin: float) -> bool | None:
    """Whether ``a`` exceeds ``b`` by more than ``margin`` (None if either is not a number)."""
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
        return None
    return a - b > margin


def fmt(x, digits: int = 2) -> str:
    """A number for the measured column: ``-`` for a missing one."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}f}"
