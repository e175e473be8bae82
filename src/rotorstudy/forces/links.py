"""All nonlinear links of an engine evaluated together (Numba), for the integrator.

A *link table* is plain arrays:

``kinds[l]``
    ``BEARING``, ``SFD`` or ``RUB``.
``params[l, :]``
    bearing: ``n_rolling, c_b, clearance, exponent, cage_ratio, spool``
    sfd: ``mu, radius, length, clearance``
    rub: ``n_blades, k_c, friction, gap, depth, angle, half_width, spool, x0, y0``
    (``x0, y0``: the disk-casing position the gap is measured from, m)

The relative coordinate of link ``l`` is ``r[2l:2l+2]`` (first body minus
second body) and its velocity ``rd[2l:2l+2]``; ``omegas[s]`` is the spin
speed of spool ``s`` in rad/s.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .kernels import bearing_kernel, rub_kernel, sfd_kernel

BEARING = 0
SFD = 1
RUB = 2
N_PARAMS = 10


@njit(cache=True)
def link_forces(r, rd, t, kinds, params, omegas, g, kmat, dmat):
    """Forces of all links and their derivatives.

    Parameters
    ----------
    r, rd : ndarray (2 L,)
        Relative displacements (m) and velocities (m/s).
    t : float
        Time, s.
    kinds : int64 array (L,)
    params : float array (L, 10)
    omegas : float array
        Spool speeds, rad/s.
    g : ndarray (2 L,), out
        Force on the first body of each link, N.
    kmat, dmat : ndarray (L, 2, 2), out
        ``-dg/dr`` (N/m) and ``-dg/drd`` (N s/m) of each link.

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
        p = params[l]
        k = kinds[l]
        kxy2 = 0.0
        dxx = 0.0
        dxy = 0.0
        dyy = 0.0
        if k == BEARING:
            om = omegas[int(p[5])]
            fx, fy, kxx, kxy, kyy = bearing_kernel(x, y, om * p[4] * t, int(p[0]), p[1], p[2], p[3])
            kxy2 = kxy
        elif k == SFD:
            fx, fy, dxx, dxy, dyy, eps = sfd_kernel(x, y, rd[2 * l], rd[2 * l + 1], p[0], p[1], p[2], p[3])
            if eps > eps_max:
                eps_max = eps
            kxx = 0.0
            kxy = 0.0
            kyy = 0.0
        else:
            om = omegas[int(p[7])]
            sign = 1.0 if om >= 0.0 else -1.0
            n = int(p[0])
            fx, fy, kxx, kxy, kxy2, kyy = rub_kernel(
                x - p[8], y - p[9], 2.0 * np.pi / n + om * t, n, p[1], p[2], p[3], p[4], p[5], p[6], sign
            )
        g[2 * l] = fx
        g[2 * l + 1] = fy
        kmat[l, 0, 0] = kxx
        kmat[l, 0, 1] = kxy
        kmat[l, 1, 0] = kxy2
        kmat[l, 1, 1] = kyy
        dmat[l, 0, 0] = dxx
        dmat[l, 0, 1] = dxy
        dmat[l, 1, 0] = dxy
        dmat[l, 1, 1] = dyy
    return eps_max
