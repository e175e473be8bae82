"""Magnitudes a study's cases can physically have: a value in the wrong unit (a clearance of
``5`` meant in um, read as 5 m) passes the schema and ends deep in a job; here it is refused
before any job, with the unit it was likely meant in.

Each entry of :data:`RANGES` is a case key (``*`` for every item of a list), its SI unit, the
range a real machine of this kind has and what it is; :func:`plausibility_problems` checks a
case block against them. The rare real case outside a range is allowed by naming its key in
the study config's ``allow_implausible`` list (``studies.<name>.case.bearing_clearance``).
NumPy-free and import-light: the DAG is built without the integrator.
"""
from __future__ import annotations

import math

from ..yamlio import key_path

#: case key path -> (SI unit, lowest, highest, what it is); the ranges span the machines the
#: project models (aeroengine and test-rig rotors, rolling bearings, squeeze films, blade rubs)
RANGES = {
    ("bearing_clearance",): ("m", 1e-8, 1e-3, "a rolling bearing's radial clearance (typically 1-50 um)"),
    ("unbalance", "*", "value"): ("kg m", 1e-9, 1e-1, "an unbalance (mass times eccentricity; a balanced rotor "
                                                      "has 1e-6 to 1e-4 kg m)"),
    ("rub", "gap"): ("m", 0.0, 1e-2, "a blade-casing gap (typically 0.1-1000 um)"),
    ("rub", "depth"): ("m", 0.0, 1e-2, "a local casing deformation (typically 1-1000 um)"),
    ("rub", "k_c"): ("N/m", 1e4, 1e12, "a blade-casing contact stiffness"),
    ("rub", "friction"): ("1", 0.0, 1.5, "a dry friction coefficient"),
    ("speed_ratio",): ("1", 0.05, 20.0, "a speed ratio of two spools"),
}

#: multipliers a value may have been meant in, per SI unit: (factor to SI, the unit's name)
LIKELY_UNITS = {"m": ((1e-6, "um"), (1e-3, "mm")), "kg m": ((1e-6, "g mm"), (1e-3, "kg mm"))}


def _values(doc, path, where=()):
    """``(key path, value)`` of every value at ``path`` in ``doc`` (``*``: every list item)."""
    if not path:
        yield where, doc
        return
    head, rest = path[0], path[1:]
    if head == "*":
        for i, item in enumerate(doc if isinstance(doc, list) else []):
            yield from _values(item, rest, (*where, i))
    elif isinstance(doc, dict) and head in doc:
        yield from _values(doc[head], rest, (*where, head))


def _suggestion(value: float, unit: str, lo: float, hi: float) -> str:
    for factor, name in LIKELY_UNITS.get(unit, ()):
        if lo <= value * factor <= hi:
            return f"; did you mean {value * factor:.3g} {unit} ({value:g} {name})?"
    return ""


def plausibility_problems(case: dict, prefix: tuple, allowed: set) -> list:
    """One line per value of the case block ``case`` (at ``prefix`` in its file) outside its
    physical range, naming the key, the value, the range and the likely unit; keys listed in
    ``allowed`` (dotted, as the messages name them) are let through."""
    out = []
    for path, (unit, lo, hi, what) in RANGES.items():
        for where, value in _values(case, path):
            key = key_path((*prefix, *where))
            if key in allowed or isinstance(value, bool) or not isinstance(value, (int, float)):
                continue
            if math.isfinite(value) and not lo <= value <= hi:
                out.append(f"{key}: {value:g} {unit} is not {what}; allowed: {lo:g} to {hi:g} {unit}"
                           f"{_suggestion(float(value), unit, lo, hi)} (if it is meant: list '{key}' under "
                           f"allow_implausible)")
    return out
