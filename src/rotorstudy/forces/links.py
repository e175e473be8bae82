"""All links of an engine evaluated together (Numba), for the integrator: the dispatch.

Each link kind has two modules: :mod:`.kinds` (``kinds/<kind>.py``: its engine entry, parameter
layout, link-table row and what the system needs of it, NumPy only) and ``<kind>.py`` (its
kernels, checked public function and readable reference twin). This module holds the table and
sends each link to its kind: the compiled dispatch below (:func:`link_phases`,
:func:`link_forces`) is the one switch on kind codes, as Numba needs it. A *link table* is plain arrays:

``kinds[l]``
    the kind's ``KIND`` code (``BEARING``, ``SFD``, ``RUB``, ``LINEAR``).
``params[l, :]``
    the kind's row (its ``link_row``; layouts named in its module) and column
    ``PHASE_SOURCE``, set by :func:`share_phases`.
``dirs[l, :, j]`` (built by :func:`direction_table`)
    ``cos, sin, cos^2, cos sin, sin^2`` of ``2 pi j / n``: rolling element or
    blade ``j`` in the frame of the first one.

The relative coordinate of link ``l`` is ``r[2l:2l+2]`` (first body minus
second body) and its velocity ``rd[2l:2l+2]``; ``omegas[s]`` is the spin
speed of spool ``s`` in rad/s and ``angle0[s]`` its angle at ``t = 0``
(rad): spool ``s`` is at ``angle0[s] + omegas[s] t``, so that a run continued
at another speed keeps every cage and blade angle continuous. An evaluation at
time ``t`` is :func:`link_phases` (the direction of each link's first rolling
element or blade: one ``cos``/``sin`` pair per distinct angle) followed by
:func:`link_forces`; the integrator calls the first once per time step and the
second once per Newton iteration.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from . import bearing, kinds, linear_bearing, rub, sfd
from .common import N_PARAMS, PHASE_SOURCE, cos_sin, element_directions

BEARING = bearing.KIND
SFD = sfd.KIND
RUB = rub.KIND
LINEAR = linear_bearing.KIND
#: a readable name of each kind code (tables, messages)
KIND_NAMES = {k.KIND: k.NAME for k in kinds.KINDS}

__all__ = ["BEARING", "SFD", "RUB", "LINEAR", "N_PARAMS", "PHASE_SOURCE", "element_count", "share_phases",
           "direction_table", "link_phases", "link_forces", "link_forces_at", "link_jacobians"]


def element_count(kind: int, row) -> int:
    """Rolling elements of a bearing, blades of a rub; 0 for the kinds that do not turn."""
    return kinds.by_code(kind).element_count(row)


def share_phases(codes: np.ndarray, params: np.ndarray) -> None:
    """Fill ``params[:, PHASE_SOURCE]``: each link that turns points to the first link turning
    at the same angle (same kind and the kind's ``phase_key``: element count, spool and, for
    bearings, cage ratio), itself if none comes before it."""
    first = {}
    for l in range(len(codes)):
        key = kinds.by_code(codes[l]).phase_key(params[l])
        params[l, PHASE_SOURCE] = l if key is None else first.setdefault((int(codes[l]), *key), l)


def direction_table(codes: np.ndarray, params: np.ndarray) -> np.ndarray:
    """``dirs[l, :, j]``: :func:`element_directions` of each bearing and rub, shape (L, 5, n_max)."""
    counts = [element_count(k, p) for k, p in zip(codes, params)]
    dirs = np.zeros((len(counts), 5, max(counts, default=0) or 1))
    for l, n in enumerate(counts):
        if n:
            dirs[l, :, :n] = element_directions(n)
    return dirs


@njit(cache=True, _nrt=False)
def link_phases(t, kinds, params, omegas, angle0, phase):
    """Direction ``phase[l] = (cos, sin)`` of each link's first rolling element or blade at ``t``
    (the kind's ``element_angle`` of its spool's angle ``angle0[s] + omegas[s] t``); the kinds
    that do not turn get ``(1, 0)``. Links at the same angle (bearings of one spool with one cage
    ratio) share one ``cos``/``sin`` evaluation: ``params[l, PHASE_SOURCE]`` names the first link
    of its angle (:func:`share_phases`).
    """
    for l in range(kinds.shape[0]):
        src = int(params[l, PHASE_SOURCE])
        k = kinds[l]
        if k != BEARING and k != RUB:
            phase[l, 0] = 1.0
            phase[l, 1] = 0.0
        elif src != l:
            phase[l, 0] = phase[src, 0]
            phase[l, 1] = phase[src, 1]
        elif k == BEARING:
            p = params[l]
            sp = int(p[bearing.SPOOL])
            phase[l, 0], phase[l, 1] = cos_sin(bearing.element_angle(p, angle0[sp] + omegas[sp] * t))
        else:
            p = params[l]
            sp = int(p[rub.SPOOL])
            phase[l, 0], phase[l, 1] = cos_sin(rub.element_angle(p, angle0[sp] + omegas[sp] * t))


@njit(cache=True, _nrt=False)
def link_forces(r, rd, phase, kinds, params, omegas, dirs, g, kmat, dmat):
    """Forces of all links and their derivatives.

    Parameters
    ----------
    r, rd : ndarray (2 L,)
        Relative displacements (m) and velocities (m/s).
    phase : ndarray (L, 2)
        First element / blade directions from :func:`link_phases`.
    kinds : int64 array (L,)
    params : float array (L, N_PARAMS)
    omegas : float array
        Spool speeds, rad/s (their signs set the rubs' friction sense).
    dirs : float array (L, 5, n_max)
        Element direction table (:func:`direction_table`).
    g : ndarray (2 L,), out
        Force on the first body of each link, N.
    kmat, dmat : ndarray (L, 2, 2), out
        ``-dg/dr`` (N/m) and ``-dg/drd`` (N s/m) of each link. Only the nonzero
        ones are written (``kmat`` of bearings, rubs and linear bearings, ``dmat`` of SFDs
        and linear bearings): pass arrays that start as zeros.

    Returns
    -------
    float
        The largest SFD eccentricity ratio (0 if there is no SFD); at or
        above 1 the SFD outputs are NaN and the caller must stop.
    """
    eps_max = 0.0
    for l in range(kinds.shape[0]):
        x = r[2 * l]
        y = r[2 * l + 1]
        k = kinds[l]
        p = params[l]
        if k == SFD:
            fx, fy, dxx, dxy, dyy, eps = sfd.link_force(x, y, rd[2 * l], rd[2 * l + 1], p)
            if eps > eps_max:
                eps_max = eps
            d = dmat[l]
            d[0, 0] = dxx
            d[0, 1] = dxy
            d[1, 0] = dxy
            d[1, 1] = dyy
        elif k == LINEAR:
            fx, fy, kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy = linear_bearing.link_force(x, y, rd[2 * l],
                                                                                        rd[2 * l + 1], p)
            m = kmat[l]
            m[0, 0] = kxx
            m[0, 1] = kxy
            m[1, 0] = kyx
            m[1, 1] = kyy
            d = dmat[l]
            d[0, 0] = cxx
            d[0, 1] = cxy
            d[1, 0] = cyx
            d[1, 1] = cyy
        else:
            if k == BEARING:
                fx, fy, kxx, kxy, kyx, kyy = bearing.link_force(x, y, phase[l, 0], phase[l, 1], dirs, l, p)
            else:
                fx, fy, kxx, kxy, kyx, kyy = rub.link_force(x, y, phase[l, 0], phase[l, 1], dirs, l, p, omegas)
            m = kmat[l]
            m[0, 0] = kxx
            m[0, 1] = kxy
            m[1, 0] = kyx
            m[1, 1] = kyy
        g[2 * l] = fx
        g[2 * l + 1] = fy
    return eps_max


@njit(cache=True, _nrt=False)
def link_forces_at(r, rd, t, kinds, params, omegas, angle0, dirs, phase, g, kmat, dmat):
    """One evaluation at time ``t``: :func:`link_phases` then :func:`link_forces`."""
    link_phases(t, kinds, params, omegas, angle0, phase)
    return link_forces(r, rd, phase, kinds, params, omegas, dirs, g, kmat, dmat)


@njit(cache=True, _nrt=False)
def link_jacobians(r, rd, phase, kinds, params, omegas, dirs, g, kmat, dmat):
    """:func:`link_forces` with the complete derivatives: ``kmat = -dg/dr`` and ``dmat =
    -dg/drd`` of every link, the SFD films' position stiffness included (the Newton matrix of a
    step leaves it out; the exact tangent of a step needs it). Writes all of ``kmat`` and
    ``dmat``; returns the largest SFD eccentricity ratio."""
    for l in range(kinds.shape[0]):
        for i in range(2):
            for j in range(2):
                kmat[l, i, j] = 0.0
                dmat[l, i, j] = 0.0
    eps_max = link_forces(r, rd, phase, kinds, params, omegas, dirs, g, kmat, dmat)
    for l in range(kinds.shape[0]):
        if kinds[l] == SFD:
            m = kmat[l]
            m[0, 0], m[0, 1], m[1, 0], m[1, 1] = sfd.link_stiffness(r[2 * l], r[2 * l + 1], rd[2 * l], rd[2 * l + 1],
                                                                    params[l])
    return eps_max
