"""The blade-casing rub kind (its force: :mod:`rotorstudy.forces.rub`): ``n_blades`` blades of a
disk against a casing with a local deformation (eqs 11-18)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import N_PARAMS

KIND = 2
NAME = "rub"
SECTION = "rubs"
#: parameter layout of its row: number of blades, casing stiffness k_c (N/m), friction
#: coefficient, gap and deformation depth (m), deformation centre and half-width (rad), index of
#: its spool, the disk-casing position the gap is measured from (m), and the constants
#: ``cos(angle)``, ``sin(angle)``, ``cos(half_width)``
(N_BLADES, K_C, FRICTION, GAP, DEPTH, ANGLE, HALF_WIDTH, SPOOL, X0, Y0, COS_ANGLE, SIN_ANGLE,
 COS_HALF_WIDTH) = range(13)
#: the static equilibrium's floor stiffness, N/m
STATIC_FLOOR = 1e6

ENTRY_SCHEMA = {
    "type": "object", "additionalProperties": False,
    "required": ["name", "disk", "casing", "n_blades", "k_c", "friction", "gap", "depth", "angle_deg",
                 "half_width_deg", "source"],
    "properties": {
        "name": {"type": "string"},
        "disk": {"$ref": "#/$defs/node"},
        "casing": {"$ref": "#/$defs/node"},
        "n_blades": {"type": "integer", "minimum": 1},
        "k_c": {"$ref": "#/$defs/positive"},
        "friction": {"$ref": "#/$defs/nonnegative"},
        "gap": {"$ref": "#/$defs/positive"},  # the force needs a gap: rub_force refuses 0
        "depth": {"$ref": "#/$defs/nonnegative"},
        "angle_deg": {"type": "number"},
        "half_width_deg": {"type": "number", "exclusiveMinimum": 0, "maximum": 180},
        "source": {"$ref": "#/$defs/source"},
    },
}


@dataclass
class RubLink:
    """Blade-casing rub between a bladed disk node and a casing node (SI, radians)."""

    name: str
    disk: int
    casing: int
    spool: str
    n_blades: int
    k_c: float
    friction: float
    gap: float
    depth: float
    angle: float
    half_width: float


def link_row(n_blades, k_c, friction, gap, depth, angle, half_width, spool, x0=0.0, y0=0.0) -> np.ndarray:
    """The link-table row of a rub (see the layout above)."""
    row = np.zeros(N_PARAMS)
    row[[N_BLADES, K_C, FRICTION, GAP, DEPTH, ANGLE, HALF_WIDTH, SPOOL, X0, Y0]] = (
        n_blades, k_c, friction, gap, depth, angle, half_width, spool, x0, y0)
    row[COS_ANGLE], row[SIN_ANGLE], row[COS_HALF_WIDTH] = math.cos(angle), math.sin(angle), math.cos(half_width)
    return row


def parse(r: dict, key: str, reg) -> RubLink:
    """A rub holds nothing at rest (an intermittent contact): no edge for the connectivity check."""
    reg.need_beam_node(r["disk"], f"{key}.disk")
    reg.need_beam_node(r["casing"], f"{key}.casing")
    if reg.node_component[r["casing"]] is reg.node_component[r["disk"]]:
        reg.fail(f"{key}.casing", f"node {r['casing']} is on the disk's own component "
                                  f"{reg.node_component[r['disk']].name}; allowed: a node of a casing component")
    spool = reg.spool_of(r["disk"])
    if spool is None:
        reg.fail(f"{key}.disk", f"node {r['disk']} is not on a spinning component")
    return RubLink(name=r["name"], disk=r["disk"], casing=r["casing"], spool=spool, n_blades=int(r["n_blades"]),
                   k_c=float(r["k_c"]), friction=float(r["friction"]), gap=float(r["gap"]), depth=float(r["depth"]),
                   angle=np.deg2rad(float(r["angle_deg"])), half_width=np.deg2rad(float(r["half_width_deg"])))


def nodes(link: RubLink) -> tuple:
    return link.disk, link.casing


def active(case, link) -> bool:
    """On when the case enables the rub (``rub.enabled``), on either support variant."""
    return bool(case.rub_enabled)


def row(link: RubLink, spool_index: dict) -> np.ndarray:
    return link_row(link.n_blades, link.k_c, link.friction, link.gap, link.depth, link.angle, link.half_width,
                    spool_index[link.spool])


def bound(link: RubLink, factor: float) -> float:
    return factor * (link.gap + link.depth + 1e-6)


def element_count(row) -> int:
    return int(row[N_BLADES])


def phase_key(row) -> tuple:
    return row[N_BLADES], row[SPOOL]


def forcing(row, omegas, reference_omega) -> tuple:
    """Its blade-passing frequency as an order of the reference spool."""
    return "blade passing", row[N_BLADES] * omegas[int(row[SPOOL])] / reference_omega
