"""The compiled correlations of the 0-1 test for chaos (:func:`rotorstudy.analysis.regimes.zero_one_test`).

A module of its own so that :mod:`rotorstudy.analysis.regimes`, whose names (``REGIMES``,
``VERDICTS``) the light jobs read, does not import Numba.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def zero_one_correlations(phi, c, n_lags):
    """The 0-1 test's K for each frequency ``c`` (see
    :func:`rotorstudy.analysis.regimes.zero_one_correlations_reference`,
    the same numbers to rounding): one pass over the samples a frequency for ``p`` and ``q``,
    then the displacements lag by lag without the complex arrays (0.55 against 2.8 ms for 360
    samples and 32 frequencies, Intel Xeon model 167)."""
    n = phi.shape[0]
    mean = 0.0
    for i in range(n):
        mean += phi[i]
    mean /= n
    p = np.empty(n)
    q = np.empty(n)
    d = np.empty(n_lags)
    out = np.empty(c.shape[0])
    lag_mean = 0.5 * (n_lags + 1)
    lag_sq = 0.0
    for k in range(1, n_lags + 1):
        lag_sq += (k - lag_mean) ** 2
    for ic in range(c.shape[0]):
        ci = c[ic]
        sp = 0.0
        sq = 0.0
        for i in range(n):
            sp += phi[i] * math.cos(ci * (i + 1))
            sq += phi[i] * math.sin(ci * (i + 1))
            p[i] = sp
            q[i] = sq
        d_mean = 0.0
        for k in range(1, n_lags + 1):
            acc = 0.0
            for i in range(n - k):
                dp = p[i + k] - p[i]
                dq = q[i + k] - q[i]
                acc += dp * dp + dq * dq
            v = acc / (n - k) - mean * mean * (1.0 - math.cos(k * ci)) / (1.0 - math.cos(ci))
            d[k - 1] = v
            d_mean += v
        d_mean /= n_lags
        num = 0.0
        dsq = 0.0
        for k in range(1, n_lags + 1):
            dc = d[k - 1] - d_mean
            num += dc * (k - lag_mean)
            dsq += dc * dc
        denom = math.sqrt(dsq * lag_sq)
        out[ic] = num / denom if denom > 0 else 0.0
    return out
