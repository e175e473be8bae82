"""Where a resonance peaks along a sweep, read on a sampled amplitude curve."""
from __future__ import annotations

import numpy as np

#: a fall of the amplitude by more than this fraction from one speed to the next is a jump (the
#: run-up has dropped off a hardening branch at its fold): the peak is then the last speed before it
JUMP_FRACTION = 0.3


def resonance_peak(speeds: np.ndarray, amplitude: np.ndarray) -> float:
    """Speed of the largest finite ``amplitude``, refined by a parabola through it and its
    neighbours; where the amplitude jumps down after it (a fold), the grid speed itself."""
    a = np.asarray(amplitude, float)
    ok = np.isfinite(a)
    if not ok.any():
        raise ValueError("no speed of the resonance sweep could be integrated (every amplitude is NaN)")
    i = int(np.nanargmax(np.where(ok, a, -np.inf)))
    if 0 < i < len(a) - 1 and ok[i - 1] and ok[i + 1]:
        y0, y1, y2 = a[i - 1], a[i], a[i + 1]
        if y2 < (1.0 - JUMP_FRACTION) * y1:
            return float(speeds[i])
        den = y0 - 2 * y1 + y2
        off = 0.5 * (y0 - y2) / den if den < 0 else 0.0
        return float(speeds[i] + np.clip(off, -1, 1) * (speeds[i + 1] - speeds[i]))
    return float(speeds[i])

