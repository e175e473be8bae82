"""The squeeze-film damper kind (its force: :mod:`rotorstudy.forces.sfd`): an outer ring in its
housing through a short-bearing pi film (eqs 6-10)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import N_PARAMS

KIND = 1
NAME = "sfd"
SECTION = "sfds"
#: parameter layout of its row: viscosity (Pa s), radius, length, clearance (m), and the two
#: constants its kernel uses, ``mu radius length^3 / clearance^3`` and ``1 / clearance``
MU, RADIUS, LENGTH, CLEARANCE, SCALE, INV_CLEARANCE = range(6)

ENTRY_SCHEMA = {
    "type": "object", "additionalProperties": False,
    "required": ["name", "ring", "housing", "mu", "radius", "length", "clearance", "source"],
    "properties": {
        "name": {"type": "string"},
        "ring": {"$ref": "#/$defs/node"},
        "housing": {"$ref": "#/$defs/node"},
        "mu": {"$ref": "#/$defs/positive"},
        "radius": {"$ref": "#/$defs/positive"},
        "length": {"$ref": "#/$defs/positive"},
        "clearance": {"$ref": "#/$defs/positive"},
        "source": {"$ref": "#/$defs/source"},
    },
}


@dataclass
class SFDLink:
    """Squeeze-film damper between an outer ring and the housing (SI units)."""

    name: str
    ring: int
    housing: int
    mu: float
    radius: float
    length: float
    clearance: float


def link_row(mu, radius, length, clearance) -> np.ndarray:
    """The link-table row of an SFD (see the layout above)."""
    row = np.zeros(N_PARAMS)
    row[[MU, RADIUS, LENGTH, CLEARANCE]] = mu, radius, length, clearance
    row[SCALE] = mu * radius * length ** 3 / clearance ** 3
    row[INV_CLEARANCE] = 1.0 / clearance
    return row


def parse(f: dict, key: str, reg) -> SFDLink:
    reg.need_node(f["ring"], f"{key}.ring")
    reg.need_node(f["housing"], f"{key}.housing")
    if f["ring"] == f["housing"]:
        reg.fail(f"{key}.housing", f"node {f['housing']} is also the SFD's ring node; "
                                   "allowed: a node of the housing, not the ring")
    reg.edges.append((f["ring"], f["housing"]))
    return SFDLink(name=f["name"], ring=f["ring"], housing=f["housing"], mu=float(f["mu"]), radius=float(f["radius"]),
                   length=float(f["length"]), clearance=float(f["clearance"]))


def nodes(link: SFDLink) -> tuple:
    return link.ring, link.housing


def active(case, link) -> bool:
    """On the nonlinear supports, the case's ``supports.sfds`` (all when it names none)."""
    return case.variant == "nonlinear" and (case.sfds is None or link.name in case.sfds)


def row(link: SFDLink, spool_index: dict) -> np.ndarray:
    return link_row(link.mu, link.radius, link.length, link.clearance)


def bound(link: SFDLink, factor: float) -> float:
    """The film's own clearance (the ring cannot leave it)."""
    return link.clearance


def linearised(row, r, k, c) -> tuple:
    """No stiffness (a pi film has no static load capacity) and the centred-to-eccentric film
    damping ``c = pi mu R L^3 / (2 C^3) / (1 - eps^2)^1.5`` at the ring's static eccentricity."""
    eps = float(np.hypot(r[0], r[1]) * row[INV_CLEARANCE])
    damping = 0.5 * np.pi * row[SCALE] / (1.0 - min(eps, 0.99) ** 2) ** 1.5
    return np.zeros((2, 2)), damping * np.eye(2)
