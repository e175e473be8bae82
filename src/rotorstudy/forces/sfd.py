"""Squeeze-film damper: short-bearing, pi-film (half-Sommerfeld) oil film force on the outer
ring (eqs 6-10), with the Sommerfeld integrals in closed form. Its Numba kernels, its checked public function and its
readable reference twin (quadrature of the film pressure, no code shared with the kernels).
The kind's engine entry, parameter layout and link-table row are in
:mod:`.kinds.sfd`.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .common import finite, need
from .kinds.sfd import CLEARANCE, INV_CLEARANCE, KIND, LENGTH, MU, RADIUS, SCALE, link_row  # noqa: F401

@njit(cache=True, _nrt=False)
def link_force(x, y, vx, vy, p):
    """Film force and damping of a link with row ``p``: ``(fx, fy, dxx, dxy, dyy, eps)``."""
    return sfd_film(x, y, vx, vy, p[SCALE], p[INV_CLEARANCE])


@njit(cache=True)
def _g1_antiderivative(alpha, eps, root, ratio):
    """Continuous antiderivative of ``1 / (1 - eps cos alpha)``."""
    h = 0.5 * alpha
    m = math.floor(h / math.pi + 0.5)
    hr = h - m * math.pi
    return 2.0 / root * (math.atan2(ratio * math.sin(hr), math.cos(hr)) + m * math.pi)


_SERIES_INV = np.array([1.0 / (k + 2) for k in range(16)])


_SERIES_COEF = np.array([0.5 * (k + 1) * (k + 2) for k in range(16)])


@njit(cache=True)
def _sommerfeld_series(eps, ca, sa, cb, sb, length):
    """``I_cc, I_cs, I_ss`` over ``[a, b]`` from the binomial series (small eps).

    ``(1 - eps c)^-3 = sum_k (k+1)(k+2)/2 eps^k c^k`` with the moments
    ``C_m = int cos^m`` from the reduction recurrence
    ``C_m = [cos^(m-1) sin]/m + (m-1)/m C_(m-2)`` and
    ``int sin cos^m = -[cos^(m+1)]/(m+1)``. Sixteen terms: error below
    ``0.05**16`` relative.
    """
    c_k = length  # C_k
    c_k1 = sb - sa  # C_(k+1)
    qa = ca  # cos(a)**(k+1)
    qb = cb
    icc = 0.0
    ics = 0.0
    iss = 0.0
    ek = 1.0
    for k in range(16):
        inv = _SERIES_INV[k]  # 1 / (k + 2), no division in the loop
        c_k2 = (qb * sb - qa * sa) * inv + (k + 1) * inv * c_k
        t = _SERIES_COEF[k] * ek
        icc += t * c_k2
        ics -= t * (qb * cb - qa * ca) * inv
        iss += t * (c_k - c_k2)
        c_k, c_k1 = c_k1, c_k2
        qa *= ca
        qb *= cb
        ek *= eps
    return icc, ics, iss


#: where a series term's factor ``(k+1)(k+2)/2 eps^k`` falls below this, the rest of the series
#: (moments at most the interval's length, terms shrinking by ``eps (k+3)/(k+1) <= 0.1``) is below
#: a hundredth of the rounding of its sum: the half-film series stops there
_SERIES_STOP = 1.0e-17


@njit(cache=True)
def _half_film_series(eps, crel, srel):
    """:func:`_sommerfeld_series` on the film half ``[rel - pi/2, rel + pi/2]`` (small eps),
    stopped where its terms no longer count (:data:`_SERIES_STOP`).

    On that interval ``cos(a) = -cos(b) = srel`` and ``sin(b) = -sin(a) = crel``, so the
    boundary terms of the moment recurrence vanish for even powers: the even moments are the
    constants ``C_0 = pi``, ``C_(k+2) = (k+1)/(k+2) C_k``, the odd ones
    ``C_1 = 2 crel``, ``C_(k+2) = 2 crel srel^(k+1)/(k+2) + (k+1)/(k+2) C_k``, and only odd
    ``k`` add to ``I_cs`` (``2 srel^(k+2)/(k+2)`` times the term's factor). The terms are taken
    in pairs (``k`` even, then odd) up to the same 16 as the general series.
    """
    s2 = srel * srel
    c_even = math.pi  # C_k, k even
    c_odd = 2.0 * crel  # C_(k+1)
    sp = s2  # srel^(k+2), k even
    icc = 0.0
    ics = 0.0
    iss = 0.0
    ek = 1.0
    for m in range(8):
        k = 2 * m
        t = _SERIES_COEF[k] * ek
        nxt = (k + 1) * _SERIES_INV[k] * c_even
        icc += t * nxt
        iss += t * (c_even - nxt)
        c_even = nxt
        ek *= eps
        # k + 1 (odd)
        inv = _SERIES_INV[k + 1]
        t = _SERIES_COEF[k + 1] * ek
        nxt = 2.0 * crel * sp * inv + (k + 2) * inv * c_odd
        icc += t * nxt
        iss += t * (c_odd - nxt)
        ics += 2.0 * t * srel * sp * inv
        sp *= s2
        c_odd = nxt
        ek *= eps
        if t < _SERIES_STOP:
            break
    return icc, ics, iss


@njit(cache=True)
def _integrals_from_g1(eps, ca, sa, cb, sb, g1):
    """``I_cc, I_cs, I_ss`` over ``[a, b]`` from ``G1 = int 1/(1 - eps cos)`` (eps >= 0.05).

    ``G2`` and ``G3`` follow by the reduction formula for
    ``int (1 - eps cos)^-(n+1)``; then ``cos^2 = ((1 - w)/eps)^2`` with
    ``w = 1 - eps cos`` gives ``I_cc = (G3 - 2 G2 + G1)/eps^2``, ``I_ss = G3 - I_cc``,
    and ``I_cs`` has the antiderivative ``(1/w - 1/(2 w^2))/eps^2``.
    """
    return _integrals_from_reciprocals(eps, sa, sb, g1, 1.0 / (1.0 - eps * eps), 1.0 / (1.0 - eps * ca),
                                       1.0 / (1.0 - eps * cb), 1.0 / (eps * eps))


@njit(cache=True)
def _integrals_from_reciprocals(eps, sa, sb, g1, is2, iwa, iwb, ie2):
    """:func:`_integrals_from_g1` with ``1/(1 - eps^2)``, ``1/w(a)``, ``1/w(b)`` and
    ``1/eps^2`` given."""
    g2 = (eps * (sb * iwb - sa * iwa) + g1) * is2
    g3 = (0.5 * eps * (sb * iwb * iwb - sa * iwa * iwa) + 1.5 * g2 - 0.5 * g1) * is2
    icc = (g3 - 2.0 * g2 + g1) * ie2
    ics = ((iwb - 0.5 * iwb * iwb) - (iwa - 0.5 * iwa * iwa)) * ie2
    iss = g3 - icc
    return icc, ics, iss


@njit(cache=True)
def sommerfeld_integrals(eps, a, b):
    """Closed-form ``int_a^b (cos^2, sin cos, sin^2) / (1 - eps cos)^3``.

    Valid for any interval and ``0 <= eps < 1``. For ``eps < 0.05`` a
    16-term binomial series is used (the closed form cancels there).
    """
    ca, sa = math.cos(a), math.sin(a)
    cb, sb = math.cos(b), math.sin(b)
    length = b - a
    if eps < 0.05:
        return _sommerfeld_series(eps, ca, sa, cb, sb, length)
    root = math.sqrt(1.0 - eps * eps)
    ratio = math.sqrt((1.0 + eps) / (1.0 - eps))
    g1 = _g1_antiderivative(b, eps, root, ratio) - _g1_antiderivative(a, eps, root, ratio)
    return _integrals_from_g1(eps, ca, sa, cb, sb, g1)


@njit(cache=True)
def half_film_integrals(eps, crel, srel):
    """``I_cc, I_cs, I_ss`` over the film half ``[rel - pi/2, rel + pi/2]``, no trig calls.

    ``(crel, srel) = (cos rel, sin rel)``. The bounds' sines and cosines follow
    from ``rel`` algebraically, and over a half of length pi the integral of
    ``1/(1 - eps cos)`` is ``(2/sqrt(1-eps^2)) atan2(k, (k^2 - 1) sin(a)/2)`` with
    ``k = sqrt((1+eps)/(1-eps))``: the half-angle tangent addition formula with
    ``b - a = pi``, whose angle always lies in (0, pi). Both arguments scaled
    by ``1 - eps > 0``, that is ``atan2(sqrt(1 - eps^2), eps sin(a))``. Same
    results as :func:`sommerfeld_integrals` on that interval.
    """
    ca, sa = srel, -crel  # a = rel - pi/2
    cb, sb = -srel, crel  # b = rel + pi/2
    if eps < 0.05:
        return _half_film_series(eps, crel, srel)
    root = math.sqrt(1.0 - eps * eps)
    # the four reciprocals from one division: w(a) w(b) = 1 - eps^2 srel^2
    wa = 1.0 - eps * ca
    wb = 1.0 - eps * cb
    e2 = eps * eps
    y = 1.0 / (root * e2 * wa * wb)
    ir = e2 * wa * wb * y  # 1 / root
    g1 = 2.0 * ir * (0.5 * math.pi - math.atan(eps * sa * ir))  # atan2(root, eps sa), root > 0
    d = e2 * root * y  # 1 / (wa wb)
    return _integrals_from_reciprocals(eps, sa, sb, g1, ir * ir, wb * d, wa * d, wa * wb * root * y)


_TWO_600 = 2.0**600


@njit(cache=True)
def _polar(x, y):
    """``(r, cos, sin)`` of the vector ``(x, y)``; ``(0, 1, 0)`` for the zero vector.

    One square root and one division where ``x*x + y*y`` is a normal number;
    below that the vector is first scaled by ``2**600`` (exact), so that a
    1e-161 m offset or a subnormal velocity still gives a unit direction.
    """
    r2 = x * x + y * y
    if r2 > 1e-290:
        r = math.sqrt(r2)
        ir = 1.0 / r
        return r, x * ir, y * ir
    if x == 0.0 and y == 0.0:
        return 0.0, 1.0, 0.0
    xs = x * _TWO_600
    ys = y * _TWO_600
    rs = math.sqrt(xs * xs + ys * ys)
    return rs / _TWO_600, xs / rs, ys / rs


@njit(cache=True)
def sfd_kernel(x, y, vx, vy, mu, radius, length, clearance):
    """Short-bearing pi-film squeeze-film force on the outer ring.

    Reynolds' short-bearing pressure for a non-rotating journal is
    ``p = 6 mu (L^2/4 - z^2) (vx cos t + vy sin t) / h^3`` with
    ``h = C - x cos t - y sin t``; the film carries it only where it is
    positive (film thinning, ``|t - psi| < pi/2`` around the velocity
    direction ``psi``), so the force is ``F = -D v`` with the symmetric,
    positive semi-definite film damping matrix
    ``D = mu R L^3 / C^3 int n n^T / (1 - eps cos(t - phi))^3 dt`` over that
    half. The boundary terms of the moving half vanish (p = 0 there), so
    ``dF/dv = -D`` exactly.

    Parameters
    ----------
    x, y, vx, vy : float
        Outer ring minus housing displacement (m) and velocity (m/s).
    mu : float
        Oil viscosity, Pa s.
    radius, length, clearance : float
        Damper radius, length and radial clearance, m.

    Returns
    -------
    fx, fy : float
        Force on the ring, N (the housing receives the opposite).
    dxx, dxy, dyy : float
        Film damping matrix ``D``, N s/m.
    eps : float
        Eccentricity ratio. For ``eps >= 1`` (ring on the housing) the film
        model does not apply: all outputs but ``eps`` are NaN and the caller
        must stop (the integrator reports it with the case and speed).
    """
    return sfd_film(x, y, vx, vy, mu * radius * length**3 / clearance**3, 1.0 / clearance)


@njit(cache=True)
def sfd_film(x, y, vx, vy, scale, inv_clearance):
    """:func:`sfd_kernel` with ``scale = mu R L^3 / C^3`` (N s/m) and ``1/C`` (1/m) given."""
    r2 = x * x + y * y
    v2 = vx * vx + vy * vy
    if r2 > 1e-290 and v2 > 1e-290:  # both unit vectors from one division
        r = math.sqrt(r2)
        v = math.sqrt(v2)
        z = 1.0 / (r * v)
        cphi, sphi = x * v * z, y * v * z
        cpsi, spsi = vx * r * z, vy * r * z
    else:
        r, cphi, sphi = _polar(x, y)
        v, cpsi, spsi = _polar(vx, vy)
        if v == 0.0:  # no squeeze: take the half a forward whirl would press
            cpsi, spsi = -sphi, cphi
    eps = r * inv_clearance
    if eps >= 1.0:
        nan = math.nan
        return nan, nan, nan, nan, nan, eps
    # velocity direction relative to the eccentricity direction
    crel = cpsi * cphi + spsi * sphi
    srel = spsi * cphi - cpsi * sphi
    icc, ics, iss = half_film_integrals(eps, crel, srel)
    # rotate the eccentric-frame matrix [[icc, ics], [ics, iss]] by phi
    c2 = cphi * cphi
    s2 = sphi * sphi
    cs = cphi * sphi
    dxx = scale * (c2 * icc - 2.0 * cs * ics + s2 * iss)
    dyy = scale * (s2 * icc + 2.0 * cs * ics + c2 * iss)
    dxy = scale * (cs * (icc - iss) + (c2 - s2) * ics)
    fx = -(dxx * vx + dxy * vy)
    fy = -(dxy * vx + dyy * vy)
    return fx, fy, dxx, dxy, dyy, eps


#: Gauss-Legendre rule on the film half for the film's position stiffness (:func:`sfd_film_stiffness`)
STIFFNESS_NODES = 64
_GL_X, _GL_W = np.polynomial.legendre.leggauss(STIFFNESS_NODES)
#: the rule's nodes as rotations from the velocity direction: ``cos, sin`` of ``pi/2 x_i``, so
#: that a node's direction is one complex product away from ``psi``'s (no trigonometry per node)
_GL_COS, _GL_SIN = np.cos(0.5 * np.pi * _GL_X), np.sin(0.5 * np.pi * _GL_X)


@njit(cache=True, fastmath={"reassoc", "contract"})
def sfd_film_stiffness(x, y, vx, vy, scale, inv_clearance):
    """The film force's position stiffness ``K = -dF/dx`` (N/m): ``(kxx, kxy, kyx, kyy)``.

    With ``F = -D(x) v`` and the film half fixed by the velocity direction (the boundary terms
    vanish, ``p = 0`` there), ``K_ac = 3 scale / C int n_a n_c (n . v) / h^4 dt`` over the half
    ``|t - psi| < pi/2``, ``h = 1 - (x cos t + y sin t) / C``; symmetric. The integrand is
    analytic on the half, and a 64-point Gauss-Legendre rule gives it to rounding up to
    ``eps`` 0.9 (1e-9 relative at 0.97). Not used by the step's Newton solve (its matrix omits
    it, a chord): by the exact tangent of a step (:mod:`rotorstudy.solver.tangent`).
    """
    v, cpsi, spsi = _polar(vx, vy)
    if v == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    for i in range(_GL_X.shape[0]):  # the node at t = psi + pi/2 x_i
        c = cpsi * _GL_COS[i] - spsi * _GL_SIN[i]
        s = spsi * _GL_COS[i] + cpsi * _GL_SIN[i]
        h = 1.0 - inv_clearance * (x * c + y * s)
        w = _GL_W[i] * (c * vx + s * vy) / (h * h * h * h)
        kxx += w * c * c
        kxy += w * c * s
        kyy += w * s * s
    f = 1.5 * math.pi * scale * inv_clearance  # 3 scale / C times the half-length pi / 2 of the rule
    return f * kxx, f * kxy, f * kxy, f * kyy


@njit(cache=True, _nrt=False)
def link_stiffness(x, y, vx, vy, p):
    """:func:`sfd_film_stiffness` of a link with row ``p``."""
    return sfd_film_stiffness(x, y, vx, vy, p[SCALE], p[INV_CLEARANCE])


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
    finite(x=x, y=y, vx=vx, vy=vy)
    need(mu > 0, "mu", mu, "> 0 Pa s")
    need(radius > 0, "radius", radius, "> 0 m")
    need(length > 0, "length", length, "> 0 m")
    need(clearance > 0, "clearance", clearance, "> 0 m")
    eps = math.hypot(x, y) / clearance
    need(eps < 1.0, "eccentricity hypot(x, y)/clearance", eps, "< 1 (the ring inside the damper clearance)")
    fx, fy, *_ = sfd_kernel(float(x), float(y), float(vx), float(vy), float(mu), float(radius), float(length), float(clearance))
    return fx, fy


def sfd_pressure_reference(theta, x, y, vx, vy, mu, length, clearance):
    """Film pressure integrated over the damper length, cavitated (pi film), N/m.

    Multiplied by the radius and integrated over the angle it gives the force.
    """
    h = clearance - x * np.cos(theta) - y * np.sin(theta)
    squeeze = vx * np.cos(theta) + vy * np.sin(theta)  # = -dh/dt
    p = mu * length**3 * squeeze / h**3  # int (6 mu / h^3)(L^2/4 - z^2) dz * (-dh/dt)
    return np.maximum(p, 0.0)


def sfd_force_reference(x, y, vx, vy, mu, radius, length, clearance, epsabs=0.0, epsrel=1e-11):
    """Brute-force quadrature of the positive film pressure over the whole circle."""
    from scipy.integrate import quad  # here: a worker that never checks the kernel need not import it

    def comp(fn):
        # split at the two points where the squeeze velocity changes sign
        psi = np.arctan2(vy, vx)
        pts = sorted(p for p in ((psi - np.pi / 2) % (2 * np.pi), (psi + np.pi / 2) % (2 * np.pi))
                     if 1e-9 < p < 2 * np.pi - 1e-9)
        val, _ = quad(
            lambda th: fn(th) * sfd_pressure_reference(th, x, y, vx, vy, mu, length, clearance),
            0.0, 2 * np.pi, points=pts or None, limit=400, epsabs=epsabs, epsrel=epsrel,
        )
        return val

    fx = -radius * comp(np.cos)
    fy = -radius * comp(np.sin)
    return fx, fy
