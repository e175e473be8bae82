"""Linear bearing or seal: a full 2x2 stiffness and damping matrix between two bodies (or a body
and ground), ``f = -(K r + C rd)``, with coefficients that may depend on speed (interpolated in
the engine layer from a table, as fluid-film bearings and seals are given by their coefficient
tables). Its Numba kernels, its
checked public function and its readable reference twin.
The kind's engine entry, parameter layout and link-table row are in
:mod:`.kinds.linear_bearing`.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .common import ForceInputError, finite
from .kinds.linear_bearing import CXX, CXY, CYX, CYY, KIND, KXX, KXY, KYX, KYY, link_row  # noqa: F401

@njit(cache=True, _nrt=False)
def link_force(x, y, vx, vy, p):
    """Force on the first body and its derivatives: ``(fx, fy, kxx, kxy, kyx, kyy, cxx, cxy, cyx,
    cyy)`` with ``k = -df/dr`` and ``c = -df/drd`` (the coefficients themselves)."""
    kxx, kxy, kyx, kyy = p[KXX], p[KXY], p[KYX], p[KYY]
    cxx, cxy, cyx, cyy = p[CXX], p[CXY], p[CYX], p[CYY]
    fx = -(kxx * x + kxy * y + cxx * vx + cxy * vy)
    fy = -(kyx * x + kyy * y + cyx * vx + cyy * vy)
    return fx, fy, kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy


def linear_bearing_force(x, y, vx, vy, *, stiffness, damping):
    """Force of a linear bearing on its first body, N.

    Parameters
    ----------
    x, y, vx, vy : float
        First minus second body displacement (m) and velocity (m/s).
    stiffness, damping : array_like (2, 2)
        ``[[kxx, kxy], [kyx, kyy]]`` (N/m) and ``[[cxx, cxy], [cyx, cyy]]`` (N s/m), finite.
    """
    finite(x=x, y=y, vx=vx, vy=vy)
    K, C = np.asarray(stiffness, float), np.asarray(damping, float)
    for name, m in (("stiffness", K), ("damping", C)):
        if m.shape != (2, 2) or not np.all(np.isfinite(m)):
            raise ForceInputError(f"{name} = {m.tolist()!r}: out of range; allowed: a finite 2x2 matrix")
    fx, fy, *_ = link_force(float(x), float(y), float(vx), float(vy), link_row(K, C))
    return fx, fy


def linear_bearing_force_reference(x, y, vx, vy, stiffness, damping):
    """``-(K r + C rd)`` with NumPy, for the tests."""
    f = -(np.asarray(stiffness) @ np.array([x, y]) + np.asarray(damping) @ np.array([vx, vy]))
    return float(f[0]), float(f[1])
