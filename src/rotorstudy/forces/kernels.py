"""Numba kernels of the nonlinear link forces (SI units, radians).

Each kernel returns the force on the *first* body of its relative coordinate
and the derivatives the implicit integrator needs. All are small pure
functions; rolling elements and blades are turned round by angle addition
from the first one's direction and a precomputed table of ``(cos, sin)(2 pi j/n)``
(:func:`element_directions`) instead of one ``sin``/``cos`` pair each. The
``*_at_phase`` forms take the first direction as ``(cos, sin)`` so the
integrator computes it once per time step, not once per Newton iteration.

The readable references that the tests compare against are in
:mod:`rotorstudy.forces.reference`.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi
_TWO_600 = 2.0**600


_TABLE_SIZE = 1024
_TABLE_STEP = 2.0 * math.pi / _TABLE_SIZE
_COS_SIN_TABLE = np.array([[math.cos(k * _TABLE_STEP), math.sin(k * _TABLE_STEP)] for k in range(_TABLE_SIZE)])


@njit(cache=True)
def cos_sin(angle):
    """``(cos, sin)(angle)`` by angle addition from a 1024-entry table.

    ``angle = k step + rest`` with ``|rest| <= step/2 = 0.0031``; the table gives
    ``(cos, sin)(k step)`` and Taylor series to ``rest**8`` (remainder below
    ``1e-21``) give ``(cos, sin)(rest)``. A quarter of the cost of ``math.cos``
    plus ``math.sin``; the error is that of the argument reduction, about
    ``1e-16 |angle|`` (the argument itself is no better).
    """
    k = math.floor(angle / _TABLE_STEP + 0.5)
    rest = angle - k * _TABLE_STEP
    r2 = rest * rest
    c_rest = 1.0 - r2 * (0.5 - r2 * (1.0 / 24.0 - r2 * (1.0 / 720.0 - r2 * (1.0 / 40320.0))))
    s_rest = rest * (1.0 - r2 * (1.0 / 6.0 - r2 * (1.0 / 120.0 - r2 * (1.0 / 5040.0))))
    i = int(k) % _TABLE_SIZE
    ck = _COS_SIN_TABLE[i, 0]
    sk = _COS_SIN_TABLE[i, 1]
    return ck * c_rest - sk * s_rest, sk * c_rest + ck * s_rest


@njit(cache=True)
def _stiffness_factor(d, exponent):
    """``d**(exponent - 1)`` for ``d > 0``, so that the load is ``c_b d * factor`` and the
    contact stiffness ``exponent c_b factor`` with no division: ``sqrt(d)`` for the
    ball law (3/2), else ``exp((exponent - 1) log d)`` (half the cost of ``pow``
    here; relative error ~1e-15)."""
    if exponent == 1.5:
        return math.sqrt(d)
    return math.exp((exponent - 1.0) * math.log(d))


@njit(cache=True)
def element_directions(n):
    """Table of the element directions ``2 pi j / n`` (``j = 0 .. n-1``) in the cage
    (or blade) frame: columns ``cos, sin, cos^2, cos sin, sin^2``, shape (n, 5)."""
    out = np.empty((n, 5))
    for j in range(n):
        c = math.cos(TWO_PI * j / n)
        s = math.sin(TWO_PI * j / n)
        out[j, 0] = c
        out[j, 1] = s
        out[j, 2] = c * c
        out[j, 3] = c * s
        out[j, 4] = s * s
    return out


@njit(cache=True, inline="always")
def _to_fixed_frame(c0, s0, fx, fy, kxx, kxy, kyx, kyy):
    """Force and stiffness from the frame turned by ``(c0, s0)`` back to the fixed frame:
    ``R f`` and ``R K R^T``."""
    gx = c0 * fx - s0 * fy
    gy = s0 * fx + c0 * fy
    # R K
    axx = c0 * kxx - s0 * kyx
    axy = c0 * kxy - s0 * kyy
    ayx = s0 * kxx + c0 * kyx
    ayy = s0 * kxy + c0 * kyy
    # (R K) R^T
    return (gx, gy, axx * c0 - axy * s0, axx * s0 + axy * c0, ayx * c0 - ayy * s0, ayx * s0 + ayy * c0)


@njit(cache=True, _nrt=False)
def bearing_at_phase(x, y, c0, s0, dirs, row, n_rolling, c_b, clearance, exponent):
    """:func:`bearing_kernel` with the first element's direction ``(c0, s0)`` given.

    The sums run in the cage frame (turned by the cage angle), where element
    ``j`` lies along the fixed table ``dirs[row, j]``
    (:func:`element_directions`): its deflection is ``X C_j + Y S_j - clearance``
    with ``(X, Y)`` the displacement in that frame, two multiply-adds and no
    trig call per element; the totals are turned back once. The table and
    its row are passed, not a slice of it: a slice is a new array object per call.
    """
    cx = c0 * x + s0 * y  # displacement in the cage frame
    cy = c0 * y - s0 * x
    table = dirs[row]  # a view: no reference counting here (_nrt=False), plain indices below
    fx = 0.0
    fy = 0.0
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    for j in range(n_rolling):
        e = table[j]
        d = cx * e[0] + cy * e[1] - clearance
        if d > 0.0:
            h = c_b * _stiffness_factor(d, exponent)
            p = h * d
            fx -= p * e[0]
            fy -= p * e[1]
            k = exponent * h
            kxx += k * e[2]
            kxy += k * e[3]
            kyy += k * e[4]
    gx, gy, axx, axy, ayx, ayy = _to_fixed_frame(c0, s0, fx, fy, kxx, kxy, kxy, kyy)
    return gx, gy, axx, axy, ayy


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
    dirs = element_directions(n_rolling).reshape(1, n_rolling, 5)
    return bearing_at_phase(x, y, math.cos(cage_angle), math.sin(cage_angle), dirs, 0,
                            n_rolling, c_b, clearance, exponent)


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
        return _sommerfeld_series(eps, ca, sa, cb, sb, math.pi)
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


@njit(cache=True, _nrt=False)
def rub_at_phase(x, y, c0, s0, dirs, row, n_blades, k_c, friction, gap, depth, half_width,
                 c_zone, s_zone, cos_half_width, spin_sign):
    """:func:`rub_kernel` with the first blade's direction ``(c0, s0)`` given (blade
    ``j`` turned from it by ``dirs[row, j]``), the deformation centre as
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
        c = table[j, 0]
        s = table[j, 1]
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
    return _to_fixed_frame(c0, s0, fx, fy, kxx, kxy, kyx, kyy)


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
    dirs = element_directions(n_blades).reshape(1, n_blades, 5)
    return rub_at_phase(x, y, math.cos(blade_angle), math.sin(blade_angle), dirs, 0, n_blades, k_c, friction, gap,
                        depth, half_width, math.cos(angle), math.sin(angle), math.cos(half_width), spin_sign)
