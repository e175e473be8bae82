"""The state of a run and what one operating point's run returns.

A :class:`State` carries the time and the angle of every spool. The integrator turns each spool
from its angle at the start of a call, so a run continued at another speed (a sweep) keeps every
forcing phase continuous: the unbalances, the bearing cages and the blades go on from where they
were, as in a real run-up. A :class:`Record` is the recorded steady state of an operating point,
with its :class:`Settling` (how the steady-state test of :mod:`.steady_state` ended).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .system import System, static_equilibrium


@dataclass
class State:
    """Full state of the model at time ``t``: displacements (m), velocities (m/s),
    accelerations (m/s^2) and the spool angles (rad, order of ``engine.spools``)."""

    t: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    angles: np.ndarray

    def copy(self) -> "State":
        return State(self.t, self.q.copy(), self.v.copy(), self.a.copy(), self.angles.copy())


@dataclass
class Settling:
    """How a recorded steady state was reached (times in s, lengths in reference revolutions)."""

    verdict: str  # one of VERDICTS
    transient_revolutions: float  # integrated at this speed before the record started
    residual: float  # last steady-state test: orbit residual max |q(t) - q(t - lag)| / peak-to-peak
    statistics_residual: float  # and the largest change of the window max/min/mean / peak-to-peak
    decay_time: float  # of the least-damped linearised mode, s
    lag_revolutions: float  # between the compared windows
    window_revolutions: float
    forcing_period_revolutions: float  # NaN if the forcing has no period within reach
    time_step: float = float("nan")  # s, the step actually used
    steps_per_revolution: int = 0  # of the reference spool, the step actually used (after max_time_step)
    lyapunov_exponent: float = float("nan")  # 1/s, of the chaos test (NaN: not tested at this speed)
    lyapunov_standard_error: float = float("nan")  # 1/s, its windows' standard error
    least_steps: int = -1  # the fewest steps at the speed after which the test can give this verdict (_Plan.least_steps)
    # the last test's residuals per recorded coordinate (2, coordinates: orbit, statistics; relative to the
    # node's peak-to-peak; steady_state.coordinate_residuals), and the coordinates with the largest of each
    coordinate_residuals: np.ndarray | None = None
    deciding: str = ""

    def describe(self) -> str:
        """The verdict in words, for messages."""
        return {"settled": f"settled (repeats to {self.residual:.2g} of the peak-to-peak)",
                "steady_irregular": f"steady but irregular (statistics stationary; residuals {self.residual:.2g} / "
                                    f"{self.statistics_residual:.2g} of the peak-to-peak stay above the tolerance"
                                    f"{'; ' + self.deciding if self.deciding else ''})",
                "unsettled": "NOT settled (transient cap reached; the record is marked"
                             f"{'; ' + self.deciding if self.deciding else ''})",
                "chaotic_state": f"chaotic state (largest Lyapunov exponent {self.lyapunov_exponent:.3g} +- "
                           f"{self.lyapunov_standard_error:.2g} 1/s, positive beyond the test's errors)"}[self.verdict]

    @property
    def settled(self) -> bool:
        """The motion repeats over the lag to the tolerance (the verdict ``settled``)."""
        return self.verdict == "settled"

    def as_attrs(self) -> dict:
        out = {k: (v if isinstance(v, str) else int(v) if isinstance(v, (bool, int)) else float(v))
               for k, v in self.__dict__.items() if k != "coordinate_residuals"}
        if self.coordinate_residuals is not None:
            out["coordinate_orbit_residuals"] = np.asarray(self.coordinate_residuals[0], float)
            out["coordinate_statistics_residuals"] = np.asarray(self.coordinate_residuals[1], float)
        out["settled"] = int(self.settled)
        return out


@dataclass
class Record:
    """Recorded steady-state samples, one row per time step, from ``t_start`` (exclusive)."""

    t: np.ndarray
    dofs: list  # (node, direction) keys
    q: np.ndarray  # (n_t, n_dofs), m
    v: np.ndarray  # (n_t, n_dofs), m/s
    t_start: float
    angles_start: np.ndarray  # spool angles at t_start, rad
    newton_per_step: float
    eps_peak: float
    settling: Settling | None = field(default=None)
    work: dict = field(default_factory=dict)  # counters over the whole run at this speed (steps, Newton...)


def start_state(system: System) -> State:
    """Static equilibrium under gravity with zero velocity, at t = 0 with every spool at angle 0."""
    q = static_equilibrium(system)
    v = np.zeros_like(q)
    angles = np.zeros(len(system.omegas))
    return State(0.0, q, v, system.acceleration(q, v, angles), angles)


def restart_state(system: System, state: State) -> State:
    """Continue from another speed's final state: keep q, v and the spool angles; make a
    consistent with this system."""
    return State(state.t, state.q.copy(), state.v.copy(), system.acceleration(state.q, state.v, state.angles),
                 state.angles.copy())
