"""What the link kinds share: checked input, and turning rolling elements and blades round.

Rolling elements and blades are turned round by angle addition from the first one's direction
and a precomputed table of ``(cos, sin)(2 pi j / n)`` (:func:`element_directions`) instead of
one ``sin``/``cos`` pair each; :func:`cos_sin` is the one trigonometric call per distinct angle
and time step. SI units, radians.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi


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
def element_directions(n):
    """Table of the element directions ``2 pi j / n`` (``j = 0 .. n-1``) in the cage
    (or blade) frame: rows ``cos, sin, cos^2, cos sin, sin^2``, shape (5, n) (a row a
    quantity, so that a loop over the elements reads each one unit-stride and vectorizes)."""
    out = np.empty((5, n))
    for j in range(n):
        c = math.cos(TWO_PI * j / n)
        s = math.sin(TWO_PI * j / n)
        out[0, j] = c
        out[1, j] = s
        out[2, j] = c * c
        out[3, j] = c * s
        out[4, j] = s * s
    return out


@njit(cache=True, inline="always")
def to_fixed_frame(c0, s0, fx, fy, kxx, kxy, kyx, kyy):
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


from .kinds import N_PARAMS, PHASE_SOURCE  # noqa: E402,F401  (the table's width, where the kinds define it)


class ForceInputError(ValueError):
    """A force model parameter or state out of its allowed range."""


def need(cond: bool, name: str, value, allowed: str) -> None:
    if not cond:
        raise ForceInputError(f"{name} = {value!r}: out of range; allowed: {allowed}")


def finite(**kw) -> None:
    for k, v in kw.items():
        need(math.isfinite(v), k, v, "a finite number")

