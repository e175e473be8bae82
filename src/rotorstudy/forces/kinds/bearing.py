"""The rolling-bearing kind (its force: :mod:`rotorstudy.forces.bearing`): a rotor node in its
outer ring, Hertz contacts of ``n_rolling`` elements with a radial clearance, the cage turning
at ``R_i / (R_o + R_i)`` of the shaft speed (eqs 1-5)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import N_PARAMS

KIND = 0
NAME = "bearing"
SECTION = "bearings"
#: parameter layout of its row: number of rolling elements, contact stiffness (N/m^exponent),
#: radial clearance (m), contact exponent, cage speed per shaft speed, index of its spool
N_ROLLING, C_B, CLEARANCE, EXPONENT, CAGE_RATIO, SPOOL = range(6)
#: the static equilibrium's floor stiffness, N/m: a rotor inside its clearance moves to contact
STATIC_FLOOR = 1e8

ENTRY_SCHEMA = {
    "type": "object", "additionalProperties": False,
    "required": ["name", "rotor", "ring", "n_rolling", "c_b", "clearance", "r_inner", "r_outer", "exponent",
                 "linear_stiffness", "source"],
    "properties": {
        "name": {"type": "string"},
        "rotor": {"$ref": "#/$defs/node"},
        "ring": {"$ref": "#/$defs/node"},
        "n_rolling": {"type": "integer", "minimum": 1},
        "c_b": {"$ref": "#/$defs/positive"},
        "clearance": {"$ref": "#/$defs/nonnegative"},
        "r_inner": {"$ref": "#/$defs/positive"},
        "r_outer": {"$ref": "#/$defs/positive"},
        "exponent": {"type": "number", "minimum": 1, "maximum": 2},
        "linear_stiffness": {"$ref": "#/$defs/positive"},
        "source": {"$ref": "#/$defs/source"},
    },
}


@dataclass
class BearingLink:
    """Rolling bearing between a rotor node and its outer ring (SI units)."""

    name: str
    rotor: int
    ring: int
    spool: str
    n_rolling: int
    c_b: float
    clearance: float
    r_inner: float
    r_outer: float
    exponent: float
    linear_stiffness: float

    @property
    def cage_ratio(self) -> float:
        """Cage speed over shaft speed, ``R_i / (R_o + R_i)`` (eq 5)."""
        return self.r_inner / (self.r_outer + self.r_inner)

    @property
    def vc_order(self) -> float:
        """Varying-compliance order ``B_n = N_b R_i / (R_o + R_i)`` (eq 30)."""
        return self.n_rolling * self.cage_ratio


def link_row(n_rolling, c_b, clearance, exponent, cage_ratio, spool) -> np.ndarray:
    """The link-table row of a bearing (see the layout above)."""
    row = np.zeros(N_PARAMS)
    row[[N_ROLLING, C_B, CLEARANCE, EXPONENT, CAGE_RATIO, SPOOL]] = n_rolling, c_b, clearance, exponent, cage_ratio, spool
    return row


def parse(b: dict, key: str, reg) -> BearingLink:
    reg.need_beam_node(b["rotor"], f"{key}.rotor")
    reg.need_node(b["ring"], f"{key}.ring")
    if b["ring"] == b["rotor"]:
        reg.fail(f"{key}.ring", f"node {b['ring']} is also the bearing's rotor node; allowed: the outer ring's own node")
    spool = reg.spool_of(b["rotor"])
    if spool is None:
        reg.fail(f"{key}.rotor", f"node {b['rotor']} is not on a spinning component")
    if b["r_outer"] <= b["r_inner"]:
        reg.fail(f"{key}.r_outer", f"{b['r_outer']} m; allowed: > r_inner ({b['r_inner']} m)")
    reg.edges.append((b["rotor"], b["ring"]))
    return BearingLink(name=b["name"], rotor=b["rotor"], ring=b["ring"], spool=spool, n_rolling=int(b["n_rolling"]),
                       c_b=float(b["c_b"]), clearance=float(b["clearance"]), r_inner=float(b["r_inner"]),
                       r_outer=float(b["r_outer"]), exponent=float(b["exponent"]),
                       linear_stiffness=float(b["linear_stiffness"]))


def nodes(link: BearingLink) -> tuple:
    return link.rotor, link.ring


def active(case, link) -> bool:
    """Rolling bearings are the nonlinear supports: off in the linear-support variant."""
    return case.variant == "nonlinear"


def row(link: BearingLink, spool_index: dict) -> np.ndarray:
    return link_row(link.n_rolling, link.c_b, link.clearance, link.exponent, link.cage_ratio, spool_index[link.spool])


def bound(link: BearingLink, factor: float) -> float:
    return factor * max(link.clearance, 1e-6)


def element_count(row) -> int:
    return int(row[N_ROLLING])


def phase_key(row) -> tuple:
    """Bearings of one spool with one element count and cage ratio turn at one angle."""
    return row[N_ROLLING], row[CAGE_RATIO], row[SPOOL]


def forcing(row, omegas, reference_omega) -> tuple:
    """Its ball-pass (varying-compliance) frequency as an order of the reference spool."""
    return "ball pass", row[N_ROLLING] * row[CAGE_RATIO] * omegas[int(row[SPOOL])] / reference_omega
