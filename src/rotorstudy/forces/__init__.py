"""Nonlinear link forces: rolling bearing, squeeze-film damper, blade-casing rub.

The public functions take scalars in SI units (angles in radians), check
their input, call the Numba kernels of :mod:`.kernels` and return ``(fx, fy)``:
the force on the *first* body of the relative coordinate; the second body
receives the opposite force. Readable references are in :mod:`.reference`.
"""
from __future__ import annotations

import math

import numpy as np

from .kernels import bearing_kernel, rub_kernel, sfd_kernel, sommerfeld_integrals


class ForceInputError(ValueError):
    """A force model parameter or state out of its allowed range."""


def _need(cond: bool, name: str, value, allowed: str) -> None:
    if not cond:
        raise ForceInputError(f"{name} = {value!r}: out of range; allowed: {allowed}")


def _finite(**kw) -> None:
    for k, v in kw.items():
        _need(math.isfinite(v), k, v, "a finite number")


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
    _finite(x=x, y=y, t=t, omega=omega)
    _need(isinstance(n_rolling, (int, np.integer)) and n_rolling >= 1, "n_rolling", n_rolling, "an integer >= 1")
    _need(c_b > 0, "c_b", c_b, "> 0 N/m^exponent")
    _need(clearance > 0, "clearance", clearance, "> 0 m")
    _need(r_inner > 0, "r_inner", r_inner, "> 0 m")
    _need(r_outer > r_inner, "r_outer", r_outer, f"> r_inner ({r_inner} m)")
    _need(1.0 <= exponent <= 2.0, "exponent", exponent, "1 to 2 (1.5 ball, 10/9 roller)")
    cage = omega * r_inner / (r_outer + r_inner) * t
    fx, fy, *_ = bearing_kernel(float(x), float(y), cage, int(n_rolling), float(c_b), float(clearance), float(exponent))
    return fx, fy


def sfd_force(x, y, vx, vy, *, mu, radius, length, clearance):
    """Short-bearing, pi-film (half-Sommerfeld) squeeze-film force on the ring (eqs 6-10).

    The positive-pressure half is the one where the film thins (within 90 deg
    of the squeeze velocity); the Sommerfeld integrals are in closed form.

    Parameters
    ----------
    x, y : float
        Outer ring minus housing displacement, m; ``hypot(x, y)`` must be
        below ``clearance``.
    vx, vy : float
        Outer ring minus housing velocity, m/s.
    mu : float
        Oil viscosity, Pa s (> 0).
    radius, length, clearance : float
        Damper radius, length and radial clearance, m (> 0).

    Returns
    -------
    (fx, fy) : tuple of float
        Force on the ring, N; the housing receives the opposite.
    """
    _finite(x=x, y=y, vx=vx, vy=vy)
    _need(mu > 0, "mu", mu, "> 0 Pa s")
    _need(radius > 0, "radius", radius, "> 0 m")
    _need(length > 0, "length", length, "> 0 m")
    _need(clearance > 0, "clearance", clearance, "> 0 m")
    eps = math.hypot(x, y) / clearance
    _need(eps < 1.0, "eccentricity hypot(x, y)/clearance", eps, "< 1 (the ring inside the damper clearance)")
    fx, fy, *_ = sfd_kernel(float(x), float(y), float(vx), float(vy), float(mu), float(radius), float(length), float(clearance))
    return fx, fy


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
    _finite(x=x, y=y, t=t, omega=omega, angle=angle)
    _need(isinstance(n_blades, (int, np.integer)) and n_blades >= 1, "n_blades", n_blades, "an integer >= 1")
    _need(k_c > 0, "k_c", k_c, "> 0 N/m")
    _need(friction >= 0, "friction", friction, ">= 0")
    _need(gap > 0, "gap", gap, "> 0 m")
    _need(depth >= 0, "depth", depth, ">= 0 m")
    _need(0 < half_width <= math.pi, "half_width", half_width, "0 < half_width <= pi rad")
    blade0 = 2.0 * math.pi / n_blades + omega * t
    fx, fy, *_ = rub_kernel(
        float(x), float(y), blade0, int(n_blades), float(k_c), float(friction), float(gap),
        float(depth), float(angle), float(half_width), 1.0 if omega >= 0 else -1.0,
    )
    return fx, fy


def unbalance_force(t, omega, unbalance, phase=0.0):
    """Unbalance force ``m e omega^2 (cos(omega t + phase), sin(omega t + phase))``, N.

    Parameters
    ----------
    unbalance : float
        Mass times eccentricity, kg m.
    """
    a = unbalance * omega * omega
    return a * math.cos(omega * t + phase), a * math.sin(omega * t + phase)


__all__ = [
    "ForceInputError", "bearing_force", "sfd_force", "rub_force", "unbalance_force",
    "bearing_kernel", "sfd_kernel", "rub_kernel", "sommerfeld_integrals",
]
