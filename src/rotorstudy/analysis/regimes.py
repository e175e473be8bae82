"""Motion regimes by measurement: period-n, quasi-periodic or chaotic.

Three indicators, each a plain function of sampled data:

- :func:`poincare_period`: the smallest ``n <= n_max`` for which the Poincare
  sequence repeats with period ``n`` within a tolerance relative to the
  response amplitude;
- :func:`incommensurate_peaks`: spectral peaks above a floor that are not
  multiples of ``f0 / d`` (``d <= max_den``), ``f0`` the forcing's common
  frequency;
- :func:`zero_one_test`: Gottwald and Melbourne's 0-1 test for chaos
  (correlation method): ``K`` near 0 for regular, near 1 for chaotic motion;
  and :func:`lyapunov_map` / :func:`lyapunov_flow` (two nearby trajectories,
  renormalised) for systems with a step function.

The label rule of :func:`classify` is:

1. ``period-n`` if the Poincare set repeats with period ``n <= n_max``;
2. otherwise ``chaotic`` if the 0-1 test gives ``K >= k_chaos`` (or a given
   largest Lyapunov exponent is positive);
3. otherwise ``quasi-periodic`` (the spectrum then shows incommensurate peaks;
   their number is stored beside the label).
"""
from __future__ import annotations

import numpy as np

REGIMES = ("period-1", "period-2", "period-3", "period-4", "period-5", "period-6", "period-7", "period-8",
           "quasi-periodic", "chaotic", "diverged")

#: the verdicts of the steady-state test (rotorstudy.solver.operating_point.run_operating_point), in the
#: order of their codes in a dataset: the motion repeats to the tolerance; it does not, but its
#: statistics are stationary (irregular motion, or a periodic one with an irregular part above the
#: tolerance); neither before the transient's cap; the state's largest Lyapunov exponent is
#: positive beyond its errors (the chaos test, where the stationarity test has no time before the cap);
#: and, given by a sweep from the classification of its record, the steady_irregular or
#: chaotic_state whose recorded nodes are all period-n within the classification's tolerance
#: (the outer rings rattling in a 1 um clearance under a periodic rotor): a state of its own,
#: sized by its residual (the irregular part's share of the peak-to-peak) and its exponent
VERDICTS = ("settled", "steady_irregular", "unsettled", "chaotic_state", "periodic_at_nodes")

#: the verdicts in words, the same in the figures' legends, the tables and the orbit states
VERDICT_WORDS = {
    "settled": "settled: repeats to the tolerance",
    "steady_irregular": "steady, irregular: stationary statistics, does not repeat",
    "unsettled": "unsettled: no verdict before the transient's cap",
    "chaotic_state": "chaotic state: largest Lyapunov exponent positive",
    "periodic_at_nodes": "periodic at the recorded nodes, irregular in the full state",
}

#: the verdicts a sweep refines to ``periodic_at_nodes`` where every recorded node is period-n
REFINED_VERDICTS = ("steady_irregular", "chaotic_state")


def refined_verdict(verdict: str, node_regimes) -> str:
    """The sweep's verdict of a speed: ``periodic_at_nodes`` for a steady_irregular or
    chaotic_state whose recorded nodes' regimes (names of :data:`REGIMES`) are all period-n,
    else the steady-state test's own."""
    labels = list(node_regimes)
    if verdict in REFINED_VERDICTS and labels and all(lab.startswith("period-") for lab in labels):
        return "periodic_at_nodes"
    return verdict


def poincare_period(points: np.ndarray, scale: float, rel_tol: float = 0.02, n_max: int = 8, stride: int = 1):
    """Smallest period of a Poincare sequence, and its spread.

    Parameters
    ----------
    points : ndarray (N, d) or (N,)
        Successive samples, ``stride`` of them per period of the forcing (a
        Poincare section when ``stride`` is 1; with a larger stride, samples at
        ``stride`` evenly spaced phases of each forcing period).
    scale : float
        The response amplitude the tolerance is relative to (e.g. peak-to-peak).
    rel_tol : float
        ``|p[k + n stride] - p[k]| <= rel_tol * scale`` for all k means period ``n``.
    n_max : int
        Largest period tested; a period ``n`` is tested only if at least one
        forcing period of comparisons (``stride`` pairs) is available.

    Returns
    -------
    (n, spread)
        ``n`` in 1..n_max forcing periods, or 0 if none; ``spread`` =
        ``max_k |p[k + n stride] - p[k]| / scale`` for that ``n`` (for ``n = 0``:
        the smallest over all candidates; NaN if no period could be tested).
    """
    p = np.asarray(points, float)
    if p.ndim == 1:
        p = p[:, None]
    p = p[np.all(np.isfinite(p), axis=1)]
    scale = max(float(scale), 1e-300)
    stride = max(int(stride), 1)
    best = np.inf
    for n in range(1, n_max + 1):
        lag = n * stride
        if len(p) - lag < stride:
            break
        spread = float(np.max(np.linalg.norm(p[lag:] - p[:-lag], axis=1))) / scale
        if spread <= rel_tol:
            return n, spread
        best = min(best, spread)
    return 0, (best if np.isfinite(best) else float("nan"))


def spectrum_peaks(f: np.ndarray, amp: np.ndarray, floor_rel: float = 1e-3):
    """Frequencies of local maxima above ``floor_rel * max(amp)`` (DC excluded)."""
    a = np.asarray(amp, float)
    if len(a) < 3:
        return np.zeros(0)
    top = a[1:].max()
    is_peak = (a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]) & (a[1:-1] > floor_rel * top)
    return f[1:-1][is_peak]


def incommensurate_peaks(f: np.ndarray, amp: np.ndarray, f0: float, floor_rel: float = 1e-3,
                         max_den: int = 8, bins: float = 2.0) -> int:
    """Number of spectral peaks that are no multiple of ``f0 / d``, ``d <= max_den``.

    ``f0`` is the common frequency of the forcing (its period's inverse). A
    periodic response (of any period up to ``max_den`` forcing periods) has
    lines only at such multiples; a peak more than ``bins`` resolution bins
    from all of them is counted. Only the ``d`` for which those multiples are
    more than ``2 bins`` apart can tell anything; if none can (a forcing period
    longer than the record allows), -1 is returned.
    """
    df = f[1] - f[0]
    dens = [d for d in range(1, max_den + 1) if f0 / d > 2 * bins * df]
    if not dens:
        return -1
    count = 0
    for fp in spectrum_peaks(f, amp, floor_rel):
        ok = False
        for d in dens:
            base = f0 / d
            if abs(fp - base * round(fp / base)) <= bins * df:
                ok = True
                break
        count += not ok
    return count


def zero_one_test(phi: np.ndarray, n_c: int = 32, seed: int = 0) -> float:
    """Gottwald-Melbourne 0-1 test for chaos, correlation method; returns the median K.

    ``phi`` is a scalar observable sampled at a coarse, non-resonant rate
    (e.g. a few samples per forcing period). K near 0: regular; near 1: chaotic.
    ``n_c`` frequencies ``c`` are drawn in (pi/5, 4 pi/5); the lags run to N/10.
    The correlations are those of :func:`rotorstudy.analysis.zero_one.zero_one_correlations`
    (compiled; imported here, so that this module stays free of Numba for the light jobs that
    read its names), whose readable twin is :func:`zero_one_correlations_reference`.
    """
    from .zero_one import zero_one_correlations

    phi = np.asarray(phi, float)
    phi = phi[np.isfinite(phi)]
    n = len(phi)
    if n < 40:
        return float("nan")
    phi = (phi - phi.mean()) / (phi.std() or 1.0)
    c = np.random.default_rng(seed).uniform(np.pi / 5, 4 * np.pi / 5, n_c)
    return float(np.median(zero_one_correlations(phi, c, n // 10)))


def zero_one_correlations_reference(phi: np.ndarray, c: np.ndarray, n_lags: int) -> np.ndarray:
    """The 0-1 test's K for each frequency ``c`` (readable NumPy twin of
    :func:`rotorstudy.analysis.zero_one.zero_one_correlations`): the translation variables
    ``p + i q = cumsum(phi e^(i c j))``, their mean square displacement ``M(k)`` over lags
    ``k = 1..n_lags`` less its oscillating part, and the correlation of that with ``k``."""
    n = len(phi)
    j = np.arange(1, n + 1)
    z = np.cumsum(phi[None, :] * np.exp(1j * c[:, None] * j[None, :]), axis=1)  # p + i q, (n_c, n)
    lags = np.arange(1, n_lags + 1)
    m = np.stack([np.mean(np.abs(z[:, k:] - z[:, :-k]) ** 2, axis=1) for k in lags], axis=1)  # (n_c, lags)
    d = m - phi.mean() ** 2 * (1 - np.cos(lags[None, :] * c[:, None])) / (1 - np.cos(c[:, None]))
    dc = d - d.mean(axis=1, keepdims=True)
    lc = lags - lags.mean()
    denom = np.sqrt(np.sum(dc**2, axis=1) * np.sum(lc**2))
    return np.where(denom > 0, dc @ lc / np.where(denom > 0, denom, 1.0), 0.0)


def lyapunov_map(step, x0, n: int = 2000, d0: float = 1e-9, discard: int = 200) -> float:
    """Largest Lyapunov exponent (per iteration) of a map ``x -> step(x)`` by two trajectories."""
    x = np.atleast_1d(np.asarray(x0, float))
    for _ in range(discard):
        x = np.atleast_1d(step(x))
    rng = np.random.default_rng(1)
    dx = rng.normal(size=x.shape)
    y = x + d0 * dx / np.linalg.norm(dx)
    total = 0.0
    for _ in range(n):
        x = np.atleast_1d(step(x))
        y = np.atleast_1d(step(y))
        d = np.linalg.norm(y - x)
        if d == 0:
            y = x + d0 * dx / np.linalg.norm(dx)
            continue
        total += np.log(d / d0)
        y = x + (y - x) * (d0 / d)
    return total / n


def lyapunov_flow(advance, x0, period: float, n: int, d0: float = 1e-8, weights=None) -> float:
    """Largest Lyapunov exponent (1/s) of a flow: ``advance(x, T)`` returns the state after T.

    Two trajectories, the second renormalised to distance ``d0`` (norm with
    optional ``weights``) after every ``period``.
    """
    x = np.asarray(x0, float).copy()
    w = np.ones_like(x) if weights is None else np.asarray(weights, float)
    rng = np.random.default_rng(2)
    dx = rng.normal(size=x.shape) * (w > 0)  # perturb only the measured components
    y = x + d0 * dx / np.linalg.norm(w * dx)
    total = 0.0
    for _ in range(n):
        x = advance(x, period)
        y = advance(y, period)
        d = np.linalg.norm(w * (y - x))
        total += np.log(d / d0)
        y = x + (y - x) * (d0 / d)
    return total / (n * period)


def classify(period: int, k01: float, lyapunov: float | None = None, k_chaos: float = 0.8) -> str:
    """Regime label from the indicators (see the module docstring for the rule)."""
    if period:
        return f"period-{period}"
    if (lyapunov is not None and np.isfinite(lyapunov) and lyapunov > 0) or (np.isfinite(k01) and k01 >= k_chaos):
        return "chaotic"
    return "quasi-periodic"


def regime_intervals(speeds: np.ndarray, labels) -> list:
    """Runs of equal labels along the speed grid: (first speed, last speed, label)."""
    out = []
    for s, lab in zip(speeds, labels):
        if out and out[-1][2] == lab:
            out[-1][1] = s
        else:
            out.append([s, s, lab])
    return [tuple(x) for x in out]
