"""Blade-casing rub: N blades against a casing with a local deformation, normal contact
stiffness and Coulomb friction against the sense of rotation (eqs 11-18). Its Numba kernels, its checked public function
and its readable reference twin (one ``cos``/``sin`` per blade, no code shared with the kernels).
The kind's engine entry, parameter layout and link-table row are in
:mod:`.kinds.rub`.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .common import element_directions, finite, need, to_fixed_frame
from .kinds.rub import (ANGLE, COS_ANGLE, COS_HALF_WIDTH, DEPTH, FRICTION, GAP, HALF_WIDTH, K_C, KIND,  # noqa: F401
                         N_BLADES, SIN_ANGLE, SPOOL, X0, Y0, link_row)

@njit(cache=True, _nrt=False)
def element_angle(p, psi):
    """Angle of the first blade (blade ``i`` of ``1..N`` at ``2 pi i / N + psi``) when its
    spool is at ``psi``, rad."""
    return 2.0 * np.pi / p[N_BLADES] + psi


@njit(cache=True, _nrt=False)
def link_force(x, y, c0, s0, dirs, l, p, omegas):
    """Force and tangent stiffness of link ``l`` with row ``p`` and its first blade at ``(c0, s0)``:
    ``(fx, fy, kxx, kxy, kyx, kyy)``; the spin sense of its spool sets the friction's."""
    sign = 1.0 if omegas[int(p[SPOOL])] >= 0.0 else -1.0
    return rub_at_phase(x - p[X0], y - p[Y0], c0, s0, dirs, l, int(p[N_BLADES]), p[K_C], p[FRICTION], p[GAP],
                        p[DEPTH], p[HALF_WIDTH], p[COS_ANGLE], p[SIN_ANGLE], p[COS_HALF_WIDTH], sign)


@njit(cache=True, _nrt=False)
def rub_at_phase(x, y, c0, s0, dirs, row, n_blades, k_c, friction, gap, depth, half_width,
                 c_zone, s_zone, cos_half_width, spin_sign):
    """:func:`rub_kernel` with the first blade's direction ``(c0, s0)`` given (blade
    ``j`` turned from it by ``dirs[row, :, j]``), the deformation centre as
    ``(c_zone, s_zone) = (cos, sin)(angle)`` and ``cos_half_width = cos(half_width)``.

    As in :func:`bearing_at_phase` the sums run in the frame of the first
    blade and are turned back once.
    """
    cx = c0 * x + s0 * y  # displacement in the blade frame
    cy = c0 * y - s0 * x
    zx = c0 * c_zone + s0 * s_zone  # deformation centre in the blade frame
    zy = c0 * s_zone - s0 * c_zone
    fs = friction * spin_sign
    fx = 0.0
    fy = 0.0
    kxx = 0.0
    kxy = 0.0
    kyx = 0.0
    kyy = 0.0
    table = dirs[row]
    for j in range(n_blades):
        c = table[0, j]
        s = table[1, j]
        g = gap
        if depth > 0.0:
            dot = c * zx + s * zy
            if dot >= cos_half_width:
                dt = math.atan2(s * zx - c * zy, dot)
                g = gap - depth * (0.5 + 0.5 * math.cos(math.pi * dt / half_width))
        p = cx * c + cy * s - g
        if p > 0.0:
            ux = c - fs * s
            uy = s + fs * c
            fn = k_c * p
            fx -= fn * ux
            fy -= fn * uy
            kxx += k_c * ux * c
            kxy += k_c * ux * s
            kyx += k_c * uy * c
            kyy += k_c * uy * s
    return to_fixed_frame(c0, s0, fx, fy, kxx, kxy, kyx, kyy)


@njit(cache=True)
def rub_kernel(x, y, blade_angle, n_blades, k_c, friction, gap, depth, angle, half_width, spin_sign):
    """Blade-casing rub force on the rotor, and its tangent stiffness.

    Blade ``i`` points along ``t_i = blade_angle + 2 pi i / N``. Its
    penetration is ``x cos t_i + y sin t_i - gap(t_i)``, where the casing's
    local deformation ``depth`` (A) narrows the gap as
    ``A (1 + cos(pi dt / beta)) / 2`` within ``|dt| <= beta`` of ``angle``,
    ``dt`` wrapped to (-pi, pi]. A penetrating blade is pushed back along
    ``-n`` with ``k_c * penetration`` and rubbed against its motion
    (``spin_sign``: sense of rotation) with Coulomb friction.

    Returns
    -------
    fx, fy : float
        Force on the rotor (blade disk), N; the casing receives the opposite.
    kxx, kxy, kyx, kyy : float
        Tangent stiffness ``-d(fx, fy)/d(x, y)``, N/m (not symmetric with friction).

    The integrator calls :func:`rub_at_phase` with stored tables and constants.
    """
    dirs = element_directions(n_blades).reshape(1, 5, n_blades)
    return rub_at_phase(x, y, math.cos(blade_angle), math.sin(blade_angle), dirs, 0, n_blades, k_c, friction, gap,
                        depth, half_width, math.cos(angle), math.sin(angle), math.cos(half_width), spin_sign)


def rub_force(x, y, t, *, omega, n_blades, k_c, friction, gap, depth, angle, half_width):
    """Rub force of N blades against a locally deformed casing, on the rotor (eqs 11-18).

    Parameters
    ----------
    x, y : float
        Blade disk minus casing displacement, m.
    t : float
        Time, s; blade ``i`` is at ``2 pi i / N + omega t``.
    omega : float
        Rotor speed, rad/s (its sign sets the sense of the friction).
    n_blades : int
        Number of blades (>= 1).
    k_c : float
        Casing (rub) stiffness, N/m (> 0).
    friction : float
        Coulomb friction coefficient (>= 0).
    gap : float
        Initial blade-casing clearance delta, m (> 0).
    depth : float
        Local casing deformation A, m (>= 0).
    angle : float
        Centre of the deformation theta, rad (any value; wrapped).
    half_width : float
        Half-width beta of the deformed zone, rad (0 < beta <= pi).

    Returns
    -------
    (fx, fy) : tuple of float
        Force on the rotor, N; the casing receives the opposite.
    """
    finite(x=x, y=y, t=t, omega=omega, angle=angle)
    need(isinstance(n_blades, (int, np.integer)) and n_blades >= 1, "n_blades", n_blades, "an integer >= 1")
    need(k_c > 0, "k_c", k_c, "> 0 N/m")
    need(friction >= 0, "friction", friction, ">= 0")
    need(gap > 0, "gap", gap, "> 0 m")
    need(depth >= 0, "depth", depth, ">= 0 m")
    need(0 < half_width <= math.pi, "half_width", half_width, "0 < half_width <= pi rad")
    blade0 = 2.0 * math.pi / n_blades + omega * t
    fx, fy, *_ = rub_kernel(
        float(x), float(y), blade0, int(n_blades), float(k_c), float(friction), float(gap),
        float(depth), float(angle), float(half_width), 1.0 if omega >= 0 else -1.0,
    )
    return fx, fy


def rub_force_reference(x, y, t, omega, n_blades, k_c, friction, gap, depth, angle, half_width):
    """Eqs (11)-(18) with the deformation zone's angle difference wrapped to (-pi, pi]."""
    theta_b = 2.0 * np.pi * np.arange(1, n_blades + 1) / n_blades + omega * t
    diff = np.angle(np.exp(1j * (theta_b - angle)))
    local_gap = np.where(
        np.abs(diff) <= half_width,
        gap - depth * (0.5 + 0.5 * np.cos(np.pi * diff / half_width)),
        gap,
    )
    d = x * np.cos(theta_b) + y * np.sin(theta_b) - local_gap
    fn = 0.5 * k_c * (np.abs(d) + d)  # eq (14)
    ft = friction * fn * np.sign(omega)  # eq (17), against the sense of rotation
    fx = np.sum(-fn * np.cos(theta_b) + ft * np.sin(theta_b))  # eqs (13), (16), (18)
    fy = np.sum(-fn * np.sin(theta_b) - ft * np.cos(theta_b))
    return fx, fy
