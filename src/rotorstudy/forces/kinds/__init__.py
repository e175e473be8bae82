"""The link kinds: one module per kind with everything but its force kernel (NumPy only, so
that the engine reader and the workflow's config checks need no Numba).

A kind's module names:

``KIND``, ``NAME``, ``SECTION``
    its code in a link table (the kernels' dispatch in :mod:`rotorstudy.forces.links`), a
    readable name, and the engine file's section of its entries;
``ENTRY_SCHEMA``
    the JSON schema of one entry (merged into the engine schema, :mod:`rotorstudy.engine.model`);
``parse(entry, key, reg)``
    the entry as the kind's dataclass, checked against the engine's node registry (which
    records what it holds for the connectivity check);
``nodes(link)``, ``active(case, link)``, ``row(link, spool_index)``, ``bound(link, factor)``
    its two bodies (second ``None``: ground), whether a case turns it on, its link-table row
    (parameter layout named in the module) and the largest relative displacement before a run
    is stopped;
``element_count(row)``, ``phase_key(row)``, ``forcing(row, omegas, reference_omega)``
    its rolling elements or blades (0: it does not turn), the key of links that turn at one
    angle (None: it does not), and the periodic forcing it adds (``(label, order)`` or None);
``STATIC_FLOOR``, ``linearised(row, r, k, c)``, ``row_at_speed(link, speeds)``
    the floor stiffness of the static equilibrium's Newton matrix (N/m), its tangent stiffness
    and damping at a static state from the cage-averaged kernel tangents ``k`` and ``c``, and
    its row at the operating point's spool speeds (None: the row does not depend on speed).

The names of the second and third groups have defaults (:data:`DEFAULTS`: a kind that does not
turn, forces nothing periodic, has the kernel's tangents at rest and a constant row); a kind
module defines only what differs.

:data:`KINDS` lists them by code (the modules of this package, found by name: a new kind is a
module here, its kernel and one branch of the dispatch).
"""
from __future__ import annotations

import pkgutil
from importlib import import_module

#: columns of a link table row (``params[l]``): the kind's own values first, then
#: ``PHASE_SOURCE``, the link whose rolling-element or blade angle this link shares
N_PARAMS = 14
PHASE_SOURCE = 13


def _linearised(row, r, k, c):
    return k, c


#: what a kind module need not define: it does not turn, forces nothing periodic, has the
#: kernel's own tangents at rest, a row that does not follow the speed and no static floor
DEFAULTS = {
    "element_count": lambda row: 0,
    "phase_key": lambda row: None,
    "forcing": lambda row, omegas, reference_omega: None,
    "linearised": _linearised,
    "row_at_speed": lambda link, speeds: None,
    "STATIC_FLOOR": 0.0,
}
#: what a kind module must define
REQUIRED = ("KIND", "NAME", "SECTION", "ENTRY_SCHEMA", "parse", "nodes", "active", "row", "bound")


def _complete(module):
    """The kind module with :data:`DEFAULTS` for what it leaves out; an incomplete one is refused."""
    missing = [name for name in REQUIRED if not hasattr(module, name)]
    if missing:
        raise TypeError(f"link kind module {module.__name__} lacks {', '.join(missing)}")
    for name, value in DEFAULTS.items():
        if not hasattr(module, name):
            setattr(module, name, value)
    return module


def _discover() -> tuple:
    mods = [_complete(import_module(f"{__name__}.{m.name}")) for m in pkgutil.iter_modules(__path__)
            if not m.name.startswith("_")]
    mods.sort(key=lambda m: m.KIND)
    codes = [m.KIND for m in mods]
    if len(set(codes)) != len(codes):
        raise RuntimeError(f"two link kinds share a code: {dict(zip([m.NAME for m in mods], codes))}")
    return tuple(mods)


#: the link kinds, by code
KINDS = _discover()


def by_code(code: int):
    """The kind module of a link-table code."""
    for k in KINDS:
        if k.KIND == int(code):
            return k
    raise KeyError(f"no link kind has code {code}")


def register(module) -> None:
    """Add a kind module that lives elsewhere (a user's own kind, a test's), kept in code order."""
    global KINDS
    if any(k.KIND == module.KIND for k in KINDS):
        raise ValueError(f"link kind code {module.KIND} is taken by {by_code(module.KIND).NAME!r}")
    KINDS = tuple(sorted((*KINDS, _complete(module)), key=lambda m: m.KIND))


def unregister(module) -> None:
    global KINDS
    KINDS = tuple(k for k in KINDS if k is not module)
