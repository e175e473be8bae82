"""The largest Lyapunov exponent of the engine's state, by its exact tangent (:mod:`.tangent`).

A tangent vector carried along the run grows, on average, as ``exp(lambda t)`` with ``lambda``
the largest Lyapunov exponent of the discrete flow (Benettin et al. 1980): renormalised every
``renormalise_steps`` steps, the mean of the logarithms of its growth per unit time converges
to ``lambda``. Positive beyond its error: nearby states separate exponentially (chaos, or a
numerical instability if it does not converge as the step is refined); negative: they
converge (a stable periodic or quasi-periodic motion). Its error is estimated from the
spread of the window means (the windows' standard error).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .state import State
from .stepping import advance


@dataclass
class LyapunovEstimate:
    """The largest Lyapunov exponent (1/s) and how it was estimated.

    ``exponent`` the mean over all windows; ``standard_error`` that of the window means;
    ``window_exponents`` each window's mean (1/s), in order, to see it converge;
    ``window_s`` the windows' length, s; ``steps_per_revolution`` the step it was computed with.
    """

    exponent: float
    standard_error: float
    window_exponents: np.ndarray
    window_s: float
    steps_per_revolution: int

    def positive(self, sigmas: float = 3.0) -> bool:
        """Whether the exponent is positive beyond ``sigmas`` standard errors."""
        return self.exponent > sigmas * self.standard_error


def window_steps(revolutions: float, steps_per_revolution: int, windows: int, renormalise_steps: int) -> int:
    """Steps in each of the ``windows`` windows of :func:`largest_lyapunov_exponent` over
    ``revolutions`` revolutions: whole renormalisation intervals, at least one (the estimate takes
    ``windows`` times this)."""
    total = int(round(revolutions * steps_per_revolution))
    return max(renormalise_steps, total // windows // renormalise_steps * renormalise_steps)


def largest_lyapunov_exponent(system, state: State, revolutions: float, windows: int = 8,
                              renormalise_steps: int = 16, newton_tol: float = 1e-13, seed: int = 0,
                              rec_dofs=None, on_run=None) -> LyapunovEstimate:
    """The largest Lyapunov exponent of ``system`` along the run from ``state`` (advanced in
    place) over ``revolutions`` revolutions of the reference spool, in ``windows`` windows.

    The tangent vector starts as a seeded random displacement and velocity scaled alike
    (displacements in m, velocities in m/s over the reference spool's angular speed), with the
    consistent acceleration's tangent; it is renormalised every ``renormalise_steps`` steps, in
    the same scaled norm of ``(dq, dv)``. ``rec_dofs`` are recorded as :func:`advance` records
    them, and each of its runs (an :class:`~.stepping.Advanced`) is handed to ``on_run``: the
    run is part of a longer one that keeps its samples and its work.
    """
    n = system.n
    omega = system.reference_omega
    rng = np.random.default_rng(seed)
    dq = rng.standard_normal((1, n))
    dv = rng.standard_normal((1, n)) * omega
    da = np.atleast_2d(system.acceleration_tangent(state.q, state.v, state.angles, dq, dv))

    def norm():
        return float(np.sqrt(np.sum(dq**2) + np.sum((dv / omega) ** 2)))

    size = norm()
    dq, dv, da = dq / size, dv / size, da / size
    per_window = window_steps(revolutions, system.steps_per_revolution, windows, renormalise_steps)
    means = []
    for _ in range(windows):
        logs = 0.0
        done = 0
        while done < per_window:
            k = min(renormalise_steps, per_window - done)
            run = advance(system, state, k, rec_dofs, newton_tol=newton_tol, tangent=(dq, dv, da))
            if on_run is not None:
                on_run(run)
            g = norm()
            logs += np.log(g)
            dq, dv, da = dq / g, dv / g, da / g
            done += k
        means.append(logs / (per_window * system.dt))
    means = np.array(means)
    return LyapunovEstimate(exponent=float(means.mean()),
                            standard_error=float(means.std(ddof=1) / np.sqrt(len(means))) if len(means) > 1 else np.inf,
                            window_exponents=means, window_s=per_window * system.dt,
                            steps_per_revolution=int(system.steps_per_revolution))
