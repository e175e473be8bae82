"""The linear bearing or seal kind (its force: :mod:`rotorstudy.forces.linear_bearing`): a full
2x2 stiffness and damping between two bodies (or a body and ground), ``f = -(K r + C rd)``, its
coefficients tabulated against the speed of a spool (interpolated linearly) or constant."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import N_PARAMS

KIND = 3
NAME = "linear_bearing"
SECTION = "linear_bearings"
#: parameter layout of its row: stiffness kxx, kxy, kyx, kyy (N/m) and damping cxx, cxy, cyx,
#: cyy (N s/m) at the operating point's speed
KXX, KXY, KYX, KYY, CXX, CXY, CYX, CYY = range(8)
#: the largest relative displacement before a run is stopped as diverged, m
BOUND = 0.1
#: the coefficient keys of an entry's table, row by row of K then C
COEFFICIENTS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")

ENTRY_SCHEMA = {
    "type": "object", "additionalProperties": False,
    "required": ["name", "nodes", *COEFFICIENTS, "source"],
    "properties": {
        "name": {"type": "string"},
        "nodes": {"type": "array", "minItems": 2, "maxItems": 2,
                  "items": {"anyOf": [{"$ref": "#/$defs/node"}, {"const": "ground"}]}},
        "spool": {"type": "string"},
        "rpm": {"type": "array", "minItems": 1, "items": {"type": "number", "minimum": 0}},
        **{c: {"$ref": "#/$defs/coefficients"} for c in COEFFICIENTS},
        "source": {"$ref": "#/$defs/source"},
    },
}


@dataclass
class LinearBearingLink:
    """Linear bearing or seal between two nodes (or a node and ground): ``f = -(K r + C rd)`` on
    the first, with ``K`` (N/m) and ``C`` (N s/m) tabulated against the speed of ``spool`` (rpm)
    and interpolated linearly between the table's speeds."""

    name: str
    node_a: int
    node_b: int | None  # None: ground
    spool: str
    rpm: np.ndarray  # (n,), increasing
    stiffness: np.ndarray  # (n, 2, 2)
    damping: np.ndarray  # (n, 2, 2)

    def coefficients_at(self, rpm: float) -> tuple:
        """``(K, C)`` at ``rpm`` of its spool (inside the table's range)."""
        k = np.array([[np.interp(rpm, self.rpm, self.stiffness[:, i, j]) for j in range(2)] for i in range(2)])
        c = np.array([[np.interp(rpm, self.rpm, self.damping[:, i, j]) for j in range(2)] for i in range(2)])
        return k, c


def link_row(stiffness, damping) -> np.ndarray:
    """The link-table row of a linear bearing from its 2x2 stiffness (N/m) and damping (N s/m)."""
    row = np.zeros(N_PARAMS)
    row[[KXX, KXY, KYX, KYY]] = np.asarray(stiffness, float).ravel()
    row[[CXX, CXY, CYX, CYY]] = np.asarray(damping, float).ravel()
    return row


def parse(lb: dict, key: str, reg) -> LinearBearingLink:
    """Coefficients tabulated against the speed of a spool (``rpm`` and a list per
    coefficient), or constant (no ``rpm``, a number per coefficient)."""
    a, b = reg.two_ends(lb["nodes"], key)
    spool = lb.get("spool") or reg.spool_of(a) or (reg.spool_of(b) if b is not None else None)
    if "rpm" not in lb:
        spool = spool or next(iter(reg.spools))  # the speed does not matter
        for c in COEFFICIENTS:
            if not isinstance(lb[c], (int, float)):
                reg.fail(f"{key}.{c}", "a list without rpm; allowed: a number (constant coefficients), or "
                                       "a list per speed of an rpm table")
        rpm = np.array([0.0, np.inf])
        values = [[lb[c], lb[c]] for c in COEFFICIENTS]
    else:
        if spool not in reg.spools:
            reg.fail(f"{key}.spool", f"{spool!r}; allowed: one of {', '.join(reg.spools)} "
                                     "(the spool whose speed the table is in; needed when neither node spins)")
        rpm = np.asarray(lb["rpm"], float)
        if np.any(np.diff(rpm) <= 0):
            reg.fail(f"{key}.rpm", f"{rpm.tolist()}; allowed: increasing speeds")
        values = []
        for c in COEFFICIENTS:
            v = lb[c] if isinstance(lb[c], list) else [lb[c]]
            if len(v) != len(rpm):
                reg.fail(f"{key}.{c}", f"{len(v)} values; allowed: one per speed of rpm ({len(rpm)})")
            values.append(v)
    table = np.array(values, float).T.reshape(len(rpm), 2, 2, 2)
    return LinearBearingLink(name=lb["name"], node_a=a, node_b=b, spool=spool, rpm=rpm, stiffness=table[:, 0],
                             damping=table[:, 1])


def nodes(link: LinearBearingLink) -> tuple:
    return link.node_a, link.node_b


def active(case, link) -> bool:
    """In both support variants."""
    return True


def row(link: LinearBearingLink, spool_index: dict) -> np.ndarray:
    """At the first speed of its table (:func:`row_at_speed` sets it per operating point)."""
    return link_row(*link.coefficients_at(link.rpm[0]))


def bound(link, factor: float) -> float:
    return BOUND


def row_at_speed(link: LinearBearingLink, speeds: dict) -> np.ndarray:
    """Its coefficients at the speed of its spool (``speeds``: rad/s by spool); ValueError
    outside its table."""
    rpm = speeds[link.spool] / (2.0 * math.pi / 60.0)  # as engine.kinematics.RPM
    if not link.rpm[0] <= rpm <= link.rpm[-1]:
        raise ValueError(f"linear_bearings: {link.name}: {rpm:.1f} rpm of {link.spool} is outside its coefficient "
                         f"table; allowed: {link.rpm[0]:g}-{link.rpm[-1]:g} rpm")
    return link_row(*link.coefficients_at(rpm))
