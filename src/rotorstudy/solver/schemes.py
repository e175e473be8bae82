"""Time schemes of the generalized-alpha family, one class each.

The step loop (:func:`~.generalized_alpha.generalized_alpha_run`), its linear operators
(:mod:`.linear_step`), the step's exact tangent (:mod:`.tangent`) and the steady-state test see a
scheme only through the constants of :class:`Scheme` (a Numba-friendly named tuple) that
:meth:`TimeScheme.constants` gives for a time step. A scheme of the family is a choice of
``(alpha_m, alpha_f, gamma, beta)`` (Chung and Hulbert 1993): the equation of motion enforced at
``n+1-alpha_m`` for inertia and ``n+1-alpha_f`` for the other forces, with the Newmark relations

    q1 = q0 + dt v0 + dt^2 ((1/2 - beta) a0 + beta a1),
    v1 = v0 + dt ((1 - gamma) a0 + gamma a1).

Adding a scheme of the family is one class here with its ``parameters`` and its allowed
``rho_inf``, registered in :data:`SCHEMES`; the case's ``integration.scheme`` names it. Each
class is parameterised by its spectral radius at infinite frequency ``rho_inf`` (the damping of
modes far above the step's resolution); :meth:`TimeScheme.amplification` is its closed-form
one-step map of a linear oscillator, what the tests hold the step loop to.
"""
from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

#: the constants of a scheme for a time step ``dt`` (s): ``alpha_m, alpha_f, gamma, beta``;
#: ``a1 = cq (q1 - q_hat)``, ``v1 = v_hat + cv (q1 - q_hat)``, ``A = K + cv Ct + cm M``; ``1 / (1 - alpha_f)``
Scheme = namedtuple("Scheme", ["dt", "am", "af", "gamma", "beta", "cq", "cv", "cm", "inv1f"])


@dataclass(frozen=True)
class TimeScheme:
    """A scheme of the generalized-alpha family with spectral radius ``rho_inf`` at infinite
    frequency (checked against the class's allowed range on construction)."""

    rho_inf: float
    name: ClassVar[str] = ""
    rho_range: ClassVar[tuple] = (0.0, 1.0)
    words: ClassVar[str] = ""

    def __post_init__(self):
        lo, hi = self.rho_range
        if not (lo <= float(self.rho_inf) <= hi):
            raise ValueError(f"rho_inf {self.rho_inf!r} for the {self.name} scheme; allowed: {lo:g} to {hi:g}")

    def parameters(self) -> tuple:
        """``(alpha_m, alpha_f, gamma, beta)``."""
        raise NotImplementedError

    def constants(self, dt: float) -> Scheme:
        """The :class:`Scheme` of a step ``dt`` (s), what the compiled step reads."""
        am, af, gamma, beta = (float(x) for x in self.parameters())
        dt = float(dt)
        return Scheme(dt, am, af, gamma, beta, 1.0 / (beta * dt * dt), gamma / (beta * dt),
                      (1.0 - am) / ((1.0 - af) * beta * dt * dt), 1.0 / (1.0 - af))

    def amplification(self, omega_dt: float, zeta: float = 0.0) -> np.ndarray:
        """The one-step map of ``(q, dt v, dt^2 a)`` of the oscillator ``a + 2 zeta omega v +
        omega^2 q = 0`` with ``omega dt = omega_dt``: the 3 x 3 matrix ``X`` with
        ``x[n+1] = X x[n]``, from the scheme's three equations (the Newmark relations and the
        equation of motion at the alpha instants) solved for the new step."""
        am, af, gamma, beta = self.parameters()
        w, z = float(omega_dt), float(zeta)
        # unknowns (q1, v1, a1) scaled (q, dt v, dt^2 a): rows are the three equations
        lhs = np.array([[1.0, 0.0, -beta],
                        [0.0, 1.0, -gamma],
                        [(1 - af) * w * w, (1 - af) * 2 * z * w, 1 - am]])
        rhs = np.array([[1.0, 1.0, 0.5 - beta],
                        [0.0, 1.0, 1.0 - gamma],
                        [-af * w * w, -af * 2 * z * w, -am]])
        return np.linalg.solve(lhs, rhs)

    def local_error(self, q: np.ndarray) -> np.ndarray:
        """Zienkiewicz and Xie's local error estimate of the displacement per step (1991), ``(beta -
        1/6) dt^2 (a[n+1] - a[n])``, from a record of displacements at every step (time first):
        ``dt^2 (a[n+1] - a[n])`` is the record's third difference to leading order, so the estimate
        is ``|beta - 1/6|`` times it, per step and column (m; three rows fewer than ``q``)."""
        am, af, gamma, beta = self.parameters()
        return abs(beta - 1.0 / 6.0) * np.abs(np.diff(np.asarray(q, float), n=3, axis=0))

    def describe(self) -> str:
        am, af, gamma, beta = self.parameters()
        return (f"{self.words} (rho_inf {float(self.rho_inf):g}: alpha_m {am:.4g}, alpha_f {af:.4g}, "
                f"gamma {gamma:.4g}, beta {beta:.4g})")


@dataclass(frozen=True)
class GeneralizedAlpha(TimeScheme):
    """Chung and Hulbert's generalized-alpha method: second order, unconditionally stable, with
    the least low-frequency dissipation for its ``rho_inf`` in [0, 1] (1: the trapezoidal rule)."""

    name: ClassVar[str] = "generalized_alpha"
    words: ClassVar[str] = "generalized-alpha (Chung and Hulbert 1993)"

    def parameters(self) -> tuple:
        rho = float(self.rho_inf)
        am = (2.0 * rho - 1.0) / (rho + 1.0)
        af = rho / (rho + 1.0)
        return am, af, 0.5 - am + af, 0.25 * (1.0 - am + af) ** 2


@dataclass(frozen=True)
class HHTAlpha(TimeScheme):
    """Hilber, Hughes and Taylor's alpha method (1977): ``alpha_m = 0``, ``alpha_f = (1 - rho_inf) /
    (1 + rho_inf)`` in [0, 1/3], second order and unconditionally stable for ``rho_inf`` in [1/2, 1]."""

    name: ClassVar[str] = "hht_alpha"
    rho_range: ClassVar[tuple] = (0.5, 1.0)
    words: ClassVar[str] = "HHT-alpha (Hilber, Hughes and Taylor 1977)"

    def parameters(self) -> tuple:
        rho = float(self.rho_inf)
        af = (1.0 - rho) / (1.0 + rho)
        return 0.0, af, 0.5 + af, 0.25 * (1.0 + af) ** 2


#: the schemes by the name a case's ``integration.scheme`` gives
SCHEMES = {cls.name: cls for cls in (GeneralizedAlpha, HHTAlpha)}


def time_scheme(integration) -> TimeScheme:
    """The scheme of a case's :class:`~.case.IntegrationOptions` (its ``scheme`` and ``rho_inf``)."""
    return SCHEMES[integration.scheme](float(integration.rho_inf))
