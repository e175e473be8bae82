"""Functions of sampled signals: Poincare sections, spectra, peak-to-peak amplitude, the power
off a period's harmonics."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def poincare_times(t_start: float, t_end: float, omega: float, phase: float = 0.0) -> np.ndarray:
    """Instants in ``(t_start, t_end]`` where ``omega t + phase`` is a multiple of 2 pi."""
    k0 = np.ceil((t_start * abs(omega) + phase) / (2 * np.pi) + 1e-9)
    k1 = np.floor((t_end * abs(omega) + phase) / (2 * np.pi) + 1e-9)
    k = np.arange(k0, k1 + 1)
    return (2 * np.pi * k - phase) / abs(omega)


def hermite_sample(t: np.ndarray, x: np.ndarray, v: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """Cubic Hermite interpolation of samples ``x`` (with derivatives ``v``) at times ``ts``.

    ``t`` must be uniformly spaced. ``x`` and ``v`` may be 2-D (time first).
    Exact (to round-off) where ``ts`` falls on a sample.
    """
    dt, i, s = _hermite_interval(t, ts, x.ndim)
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return h00 * x[i] + h10 * dt * v[i] + h01 * x[i + 1] + h11 * dt * v[i + 1]


def poincare_section(t: np.ndarray, x: np.ndarray, v: np.ndarray, omega: float, phase: float = 0.0):
    """Poincare section of a recorded signal, once per period ``2 pi / omega``.

    Returns
    -------
    (ts, xs, vs)
        Section instants (s), displacements and velocities there.
    """
    ts = poincare_times(t[0], t[-1], omega, phase)
    if len(ts) == 0:
        return ts, x[:0], v[:0]
    return ts, hermite_sample(t, x, v, ts), _hermite_derivative(t, x, v, ts)


def _hermite_interval(t, ts, ndim):
    """Step, left sample index and local coordinate in [0, 1] of each time ``ts``."""
    dt = t[1] - t[0]
    pos = (ts - t[0]) / dt
    i = np.clip(np.floor(pos + 1e-9).astype(int), 0, len(t) - 2)
    s = np.clip(pos - i, 0.0, 1.0)
    return dt, i, (s[:, None] if ndim > 1 else s)


def _hermite_derivative(t, x, v, ts):
    """Derivative of the cubic Hermite interpolant of :func:`hermite_sample`."""
    dt, i, s = _hermite_interval(t, ts, x.ndim)
    d00 = (6 * s**2 - 6 * s) / dt
    d10 = 3 * s**2 - 4 * s + 1
    d01 = (-6 * s**2 + 6 * s) / dt
    d11 = 3 * s**2 - 2 * s
    return d00 * x[i] + d10 * v[i] + d01 * x[i + 1] + d11 * v[i + 1]


def amplitude_spectrum(t: np.ndarray, x: np.ndarray):
    """One-sided amplitude spectrum with a Hann window, mean removed.

    The window's coherent gain is divided out, so that a sinusoid of
    amplitude ``a`` at a bin frequency shows a peak of height ``a``.
    Resolution is ``1 / duration``.

    Returns
    -------
    (freq_hz, amplitude)
    """
    n = len(t)
    dt = t[1] - t[0]
    w = np.hanning(n)
    xm = x - x.mean(axis=0)
    spec = np.fft.rfft(xm * (w[:, None] if x.ndim > 1 else w), axis=0)
    amp = 2.0 * np.abs(spec) / w.sum()
    return np.fft.rfftfreq(n, dt), amp


def peak_to_peak(x: np.ndarray) -> np.ndarray:
    """``max - min`` along time (axis 0)."""
    return np.max(x, axis=0) - np.min(x, axis=0)


@dataclass(frozen=True)
class OffHarmonicLine:
    """What a signal carries besides the harmonics of a period (:func:`off_harmonic_line`).

    ``share``: the share of its power (mean removed, Hann window) outside the bins of the
    harmonics ``k / period``; ``order``: the strongest spectral line outside them, in orders of
    ``1 / period`` (interpolated on a zero-padded spectrum); ``nu``: its distance to the nearest
    harmonic, in (0, 1/2] (a second frequency's rotation number up to its sign: 1/2 for a
    period doubling, 1/q for period q); ``resolution``: one bin of the record, in orders
    (``period / duration``).
    """

    share: float
    order: float
    nu: float
    resolution: float

    def near_fraction(self, max_denominator: int = 4):
        """``(p, q)`` with ``q <= max_denominator`` whose ``p/q`` is within one bin of ``nu``
        (the line is then a subharmonic of the period at the record's resolution), else None."""
        best = None
        for q in range(2, max_denominator + 1):
            for p in range(1, q // 2 + 1):
                d = abs(self.nu - p / q)
                if d <= self.resolution and (best is None or d < best[0]):
                    best = (d, p, q)
        return None if best is None else best[1:]


def off_harmonic_line(x: np.ndarray, dt: float, period: float, pad: int = 16) -> OffHarmonicLine:
    """The power of the samples ``x`` (step ``dt``, s) off the harmonics of ``period`` (s) and its
    strongest line there (:class:`OffHarmonicLine`). A harmonic's bins are those within 1.5 bins
    of ``k / period`` (the Hann window's main lobe); the line's order is the maximum of the
    spectrum zero-padded ``pad`` times, outside those bins. A periodic signal of that period has
    ``share`` at rounding level; a quasi-periodic one, lines at ``k +- nu``."""
    n = len(x)
    xm = (np.asarray(x, float) - np.mean(x)) * np.hanning(n)
    p = np.abs(np.fft.rfft(xm)) ** 2
    order = np.fft.rfftfreq(n, dt) * period  # bin frequencies in orders of 1/period
    bin_order = order[1]
    on = np.abs(order - np.round(order)) <= 1.5 * bin_order
    on[0] = True
    total = p[1:].sum()
    share = float(p[~on].sum() / total) if total > 0 else 0.0
    pp = np.abs(np.fft.rfft(xm, pad * n)) ** 2
    fine = np.fft.rfftfreq(pad * n, dt) * period
    off = np.abs(fine - np.round(fine)) > 1.5 * bin_order
    if not off.any() or total == 0:
        return OffHarmonicLine(share, float("nan"), float("nan"), float(bin_order))
    k = int(np.flatnonzero(off)[np.argmax(pp[off])])
    line = float(fine[k])
    return OffHarmonicLine(share, line, float(abs(line - round(line))), float(bin_order))
