"""Rolling bearing: Hertz contact of the rolling elements with a radial clearance, the cage
turning with the shaft (varying compliance, eqs 1-5). Its Numba kernels, its checked public
function and its readable reference twin (which shares no code with the kernels); the kind's
engine entry, parameter layout and link-table row are in :mod:`.kinds.bearing`.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .common import element_directions, finite, need, to_fixed_frame
from .kinds.bearing import C_B, CAGE_RATIO, CLEARANCE, EXPONENT, KIND, N_ROLLING, SPOOL, link_row  # noqa: F401

@njit(cache=True, _nrt=False)
def element_angle(p, psi):
    """Angle of the first rolling element (the cage) when its spool is at ``psi``, rad."""
    return p[CAGE_RATIO] * psi


@njit(cache=True, _nrt=False)
def link_force(x, y, c0, s0, dirs, l, p):
    """Force and tangent stiffness of link ``l`` with row ``p`` and its cage at ``(c0, s0)``:
    ``(fx, fy, kxx, kxy, kyx, kyy)``."""
    fx, fy, kxx, kxy, kyy = bearing_at_phase(x, y, c0, s0, dirs, l, int(p[N_ROLLING]), p[C_B], p[CLEARANCE],
                                             p[EXPONENT])
    return fx, fy, kxx, kxy, kxy, kyy


@njit(cache=True, _nrt=False)
def bearing_at_phase(x, y, c0, s0, dirs, row, n_rolling, c_b, clearance, exponent):
    """:func:`bearing_kernel` with the first element's direction ``(c0, s0)`` given.

    The sums run in the cage frame (turned by the cage angle), where element
    ``j`` lies along the fixed table ``dirs[row, :, j]``
    (:func:`element_directions`): its deflection is ``X C_j + Y S_j - clearance``
    with ``(X, Y)`` the displacement in that frame, two multiply-adds and no
    trig call per element; the totals are turned back once. The table and
    its row are passed, not a slice of it: a slice is a new array object per call.
    """
    cx = c0 * x + s0 * y  # displacement in the cage frame
    cy = c0 * y - s0 * x
    table = dirs[row]  # a view: no reference counting here (_nrt=False), plain indices below
    if exponent == 1.5:
        fx, fy, kxx, kxy, kyy = _ball_sums(cx, cy, table[0], table[1], table[2], table[3], table[4], n_rolling,
                                           clearance)
    else:
        fx, fy, kxx, kxy, kyy = _contact_sums(cx, cy, table[0], table[1], table[2], table[3], table[4], n_rolling,
                                              clearance, exponent)
    k = exponent * c_b  # load c_b d^e, contact stiffness e c_b d^(e-1)
    gx, gy, axx, axy, ayx, ayy = to_fixed_frame(c0, s0, c_b * fx, c_b * fy, k * kxx, k * kxy, k * kxy, k * kyy)
    return gx, gy, axx, axy, ayy


@njit(cache=True, inline="always")
def _add_element(h, d, c, s, cc, cs, ss, fx, fy, kxx, kxy, kyy):
    """One element's share of the contact sums, ``h = d^(e-1)``: its load ``h d`` against the
    direction ``(c, s)`` and its stiffness ``h (c^2, cs, s^2)`` (inlined into the loops)."""
    p = h * d
    return fx - p * c, fy - p * s, kxx + h * cc, kxy + h * cs, kyy + h * ss


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _ball_sums(cx, cy, tc, ts, tcc, tcs, tss, n, clearance):
    """The ball law's (3/2) sums over the elements in the cage frame, per unit ``c_b``:
    ``-sum d^(3/2) (C, S)`` and ``sum d^(1/2) (C^2, CS, S^2)`` over the elements with
    ``d = cx C + cy S - clearance > 0``. No branch: an element out of contact has
    ``max(d, 0) = 0`` and adds zero, so the loop vectorizes (square roots and all)."""
    fx = 0.0
    fy = 0.0
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    for j in range(n):
        d = max(cx * tc[j] + cy * ts[j] - clearance, 0.0)
        fx, fy, kxx, kxy, kyy = _add_element(math.sqrt(d), d, tc[j], ts[j], tcc[j], tcs[j], tss[j], fx, fy, kxx, kxy,
                                             kyy)
    return fx, fy, kxx, kxy, kyy


@njit(cache=True, _nrt=False)
def _contact_sums(cx, cy, tc, ts, tcc, tcs, tss, n, clearance, exponent):
    """:func:`_ball_sums` for any exponent: ``-sum d^e (C, S)`` and ``sum d^(e-1) (C^2, CS,
    S^2)``; the power only for the elements in contact (``exp((e-1) log d)``: half the cost
    of ``pow`` here, relative error ~1e-15)."""
    fx = 0.0
    fy = 0.0
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    for j in range(n):
        d = cx * tc[j] + cy * ts[j] - clearance
        if d > 0.0:
            fx, fy, kxx, kxy, kyy = _add_element(math.exp((exponent - 1.0) * math.log(d)), d, tc[j], ts[j], tcc[j],
                                                 tcs[j], tss[j], fx, fy, kxx, kxy, kyy)
    return fx, fy, kxx, kxy, kyy


@njit(cache=True)
def bearing_kernel(x, y, cage_angle, n_rolling, c_b, clearance, exponent):
    """Hertz contact force of a rolling bearing on the rotor, and its stiffness.

    Parameters
    ----------
    x, y : float
        Rotor minus outer ring displacement, m.
    cage_angle : float
        Angle of the first rolling element, rad (``omega_cage * t``); element
        ``j`` is at ``cage_angle + 2 pi j / n_rolling``.
    n_rolling : int
    c_b : float
        Hertz contact stiffness, N/m**exponent.
    clearance : float
        Radial clearance, m.
    exponent : float
        1.5 (ball) or 10/9 (roller).

    Returns
    -------
    fx, fy : float
        Force on the rotor, N (the outer ring receives the opposite).
    kxx, kxy, kyy : float
        Tangent stiffness ``-d(fx, fy)/d(x, y)``, N/m (symmetric).

    The integrator calls :func:`bearing_at_phase` with a stored direction table.
    """
    dirs = element_directions(n_rolling).reshape(1, 5, n_rolling)
    return bearing_at_phase(x, y, math.cos(cage_angle), math.sin(cage_angle), dirs, 0,
                            n_rolling, c_b, clearance, exponent)


def bearing_force(x, y, t, *, omega, n_rolling, c_b, clearance, r_inner, r_outer, exponent):
    """Hertz contact force of a rolling bearing on the rotor (eqs 1-5).

    Parameters
    ----------
    x, y : float
        Rotor minus outer ring displacement, m (eq 3).
    t : float
        Time, s.
    omega : float
        Shaft speed, rad/s; the cage turns at ``omega r_inner / (r_outer + r_inner)``.
    n_rolling : int
        Number of rolling elements (>= 1).
    c_b : float
        Contact stiffness, N/m**exponent (> 0).
    clearance : float
        Radial clearance, m (> 0).
    r_inner, r_outer : float
        Inner and outer ring radii, m (0 < r_inner < r_outer).
    exponent : float
        1.5 for ball bearings, 10/9 for roller bearings.

    Returns
    -------
    (fx, fy) : tuple of float
        Force on the rotor, N; the paper's ``F_b`` (on the outer ring) is its opposite.
    """
    finite(x=x, y=y, t=t, omega=omega)
    need(isinstance(n_rolling, (int, np.integer)) and n_rolling >= 1, "n_rolling", n_rolling, "an integer >= 1")
    need(c_b > 0, "c_b", c_b, "> 0 N/m^exponent")
    need(clearance > 0, "clearance", clearance, "> 0 m")
    need(r_inner > 0, "r_inner", r_inner, "> 0 m")
    need(r_outer > r_inner, "r_outer", r_outer, f"> r_inner ({r_inner} m)")
    need(1.0 <= exponent <= 2.0, "exponent", exponent, "1 to 2 (1.5 ball, 10/9 roller)")
    cage = omega * r_inner / (r_outer + r_inner) * t
    fx, fy, *_ = bearing_kernel(float(x), float(y), cage, int(n_rolling), float(c_b), float(clearance), float(exponent))
    return fx, fy


def bearing_force_reference(x, y, t, omega, n_rolling, c_b, clearance, r_inner, r_outer, exponent):
    """Eqs (1)-(5): force on the rotor is minus the paper's F_b (its force on the ring)."""
    omega_cage = omega * r_inner / (r_outer + r_inner)
    beta = omega_cage * t + 2.0 * np.pi / n_rolling * np.arange(n_rolling)
    delta = x * np.cos(beta) + y * np.sin(beta) - clearance
    load = np.where(delta > 0.0, c_b * np.clip(delta, 0.0, None) ** exponent, 0.0)
    fb_x = np.sum(load * np.cos(beta))
    fb_y = np.sum(load * np.sin(beta))
    return -fb_x, -fb_y
