"""Spool kinematics: spin speeds, forcing orders and the common period of a set of orders.

An *order* is a frequency in units of the reference spool's rotation
frequency (the spool whose ``speed_ratio`` is 1): rotor2's unbalance at speed
ratio 1.5 has order 2/3; a ball bearing on rotor1 with 18 balls and cage ratio
0.4 excites at order 7.2 = 36/5 (the ball-pass, or varying-compliance,
frequency of eq 30). Orders that are ratios of small integers have a common
period, the smallest time after which every one of them has turned a whole
number of cycles; :func:`common_period` gives it in revolutions of the
reference spool, or ``None`` when one order is not such a ratio.
"""
from __future__ import annotations

from fractions import Fraction
from math import gcd, lcm

import numpy as np

RPM = 2.0 * np.pi / 60.0  # rad/s per rpm

#: largest denominator accepted when an order is read as a fraction, and the
#: relative tolerance of that reading
MAX_DENOMINATOR = 1000
ORDER_RTOL = 1e-9


def reference_spool(engine) -> str:
    """The name of the reference spool (``speed_ratio == 1``; the first such), whose rpm every
    speed of a case or study is given in."""
    return next((name for name, ratio in engine.spools.items() if np.isclose(ratio, 1.0)), next(iter(engine.spools)))


def spool_speeds(engine, reference_rpm: float, speed_ratio: float | None = None) -> dict:
    """Spin speed (rad/s) of every spool for a reference-spool speed in rpm.

    The reference spool is the one with ``speed_ratio == 1``. With
    ``speed_ratio`` given, every other spool runs at ``reference / speed_ratio``
    (the paper's lambda = omega1 / omega2) instead of the file's ratio.
    """
    out = {}
    for name, ratio in engine.spools.items():
        if speed_ratio is not None and not np.isclose(ratio, 1.0):
            ratio = 1.0 / speed_ratio
        out[name] = reference_rpm * RPM * ratio
    return out


def rational_order(x: float, max_denominator: int = MAX_DENOMINATOR) -> Fraction | None:
    """``x`` as a fraction ``p/q`` with ``q <= max_denominator``, or ``None`` if it is not one
    (to the relative tolerance ``ORDER_RTOL``)."""
    if not np.isfinite(x) or x <= 0:
        return None
    frac = Fraction(float(x)).limit_denominator(max_denominator)
    if frac == 0 or abs(float(frac) - x) > ORDER_RTOL * abs(x):
        return None
    return frac


def common_period(orders, max_denominator: int = MAX_DENOMINATOR) -> Fraction | None:
    """Common period of forcing orders, in revolutions of the reference spool.

    For orders ``p_i / q_i`` in lowest terms the forcing repeats after
    ``lcm(q_i) / gcd(p_i)`` revolutions. ``None`` if an order is not a ratio of
    integers with a denominator up to ``max_denominator`` (the forcing is then
    quasi-periodic and has no period), or if there are no orders.
    """
    fracs = [rational_order(float(o), max_denominator) for o in orders]
    if not fracs or any(f is None for f in fracs):
        return None
    num = 0
    den = 1
    for f in fracs:
        num = gcd(num, f.numerator)
        den = lcm(den, f.denominator)
    return Fraction(den, num)
