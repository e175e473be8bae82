"""The engine as a periodic-orbit problem (:mod:`rotorstudy.orbits`): its flow map over the
forcing period from a Poincare section, integrated with the study's generalized-alpha step, a
scale for its states and, at each speed, a start of its own (the settled time integration, with
its largest Lyapunov exponent: where that is positive no periodic orbit attracts)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..orbits import OrbitProblem
from .state import State
from .stepping import advance
from .system import build_system

#: the link solve's tolerance inside a flow map, m: its differences must not be the solver's noise
FLOW_NEWTON_TOL = 1e-13

#: the longer test of a speed the first one leaves undecided (:meth:`EngineOrbits.longer_test`):
#: the exponent's run (revolutions, windows) and the record whose spectrum is taken (revolutions,
#: the exponent's run included: about 50 forcing periods at speed ratio 1.5)
LONGER_LYAPUNOV_REVOLUTIONS = 512.0
LONGER_LYAPUNOV_WINDOWS = 16
LONGER_RECORD_REVOLUTIONS = 1536.0


@dataclass
class LongerTest:
    """A longer look at a settled state (:meth:`EngineOrbits.longer_test`): its largest Lyapunov
    exponent over a longer run and, at each recorded DOF, the power its displacement carries off
    the forcing period's harmonics (:class:`~rotorstudy.analysis.signals.OffHarmonicLine`) over
    ``revolutions`` revolutions of the reference spool."""

    lyapunov: object  # LyapunovEstimate
    lines: dict  # (node, direction) -> OffHarmonicLine
    revolutions: float

    @property
    def strongest(self):
        """``(dof, line)`` of the recorded DOF with the largest share of power off the harmonics."""
        return max(self.lines.items(), key=lambda kv: kv[1].share)


def forcing_period_steps(system) -> int:
    """Time steps of one forcing period of ``system`` (ValueError if it has none, or if it is
    not a whole number of steps)."""
    t_f = system.forcing_period()
    if t_f is None:
        raise ValueError(f"{system.describe()}: the forcing has no common period; a periodic orbit does not exist")
    steps = float(t_f) * system.steps_per_revolution
    if abs(steps - round(steps)) > 1e-9:
        raise ValueError(f"{system.describe()}: a forcing period of {t_f} revolutions is not a whole number of "
                         f"steps at {system.steps_per_revolution} per revolution")
    return int(round(steps))


def section_state(system, x, angles) -> State:
    """The integrator's state at a section: ``x = (q, v)``, the spools at ``angles``, and the
    acceleration of the equation of motion there."""
    n = system.n
    q, v = x[:n].copy(), x[n:].copy()
    return State(0.0, q, v, system.acceleration(q, v, angles), np.asarray(angles, float).copy())


def engine_flow(system, angles, newton_tol: float = FLOW_NEWTON_TOL):
    """The flow map of ``system`` over its forcing period from a section where the spools are
    at ``angles`` (rad): ``x = (q, v) -> (q, v)`` one forcing period later, from the consistent
    acceleration, with the link solve's tolerance tightened to ``newton_tol`` (m).

    Returns ``(flow, steps)``.
    """
    steps = forcing_period_steps(system)
    angles = np.asarray(angles, float).copy()

    def flow(x):
        st = section_state(system, x, angles)
        advance(system, st, steps, newton_tol=newton_tol)
        return np.concatenate([st.q, st.v])

    return flow, steps


def section_tangent(system, x, angles, dX):
    """The rows of ``dX`` (k, 2n) as tangent vectors ``(dq, dv, da)`` at the section state
    ``x = (q, v)`` where the spools are at ``angles``: ``da`` the tangent of the consistent
    acceleration there."""
    n = system.n
    dX = np.atleast_2d(np.asarray(dX, float))
    dq, dv = dX[:, :n].copy(), dX[:, n:].copy()
    return dq, dv, np.atleast_2d(system.acceleration_tangent(x[:n], x[n:], angles, dq, dv))


def engine_flow_jvp(system, angles, newton_tol: float = FLOW_NEWTON_TOL):
    """The flow map of :func:`engine_flow` with its exact derivative (:mod:`.tangent`):
    ``jvp(x, dX) -> (Phi(x), dX dPhi/dx^T)`` for the rows of ``dX`` (k, 2n), the tangent of the
    consistent acceleration at the section included; one run carries all k vectors."""
    steps = forcing_period_steps(system)
    angles = np.asarray(angles, float).copy()

    def jvp(x, dX):
        st = section_state(system, x, angles)
        dq, dv, da = section_tangent(system, np.asarray(x, float), angles, dX)
        advance(system, st, steps, newton_tol=newton_tol, tangent=(dq, dv, da))
        return np.concatenate([st.q, st.v]), np.hstack([dq, dv])

    return jvp


def engine_scale(system, x) -> np.ndarray:
    """A scale for engine states: the largest displacement magnitude of ``x`` for every
    displacement, and that times the reference spool's angular speed for every velocity."""
    n = system.n
    d = max(float(np.max(np.abs(x[:n]))), 1e-12)
    return np.concatenate([np.full(n, d), np.full(n, d * system.reference_omega)])


class EngineOrbits:
    """The periodic orbits of ``case`` along the reference speed (rpm) through the section where
    the spools are at ``angles``: the systems at the speeds met (sharing the speed-independent
    parts; the last ``keep`` are kept), their flows and exact tangents, and at each speed a start
    of its own, the settled time integration from the static equilibrium, with the largest
    Lyapunov exponent of the state there.

    ``angles`` must be a whole number of forcing periods from zero (the static start's), as
    every settled start is made to be (:meth:`settled`): all sections are then one.
    ``lyapunov_revolutions`` and ``lyapunov_windows`` set the exponent's run
    (:func:`~.lyapunov.largest_lyapunov_exponent`); it counts as positive beyond
    ``lyapunov_sigmas`` standard errors. ``built``: systems of ``case`` already built, kept as
    the ones at their speeds.
    """

    def __init__(self, case, angles, engine=None, newton_tol: float = FLOW_NEWTON_TOL, keep: int = 8,
                 lyapunov_revolutions: float = 64.0, lyapunov_windows: int = 8, lyapunov_sigmas: float = 3.0,
                 built=(), longer_revolutions: float = LONGER_LYAPUNOV_REVOLUTIONS,
                 longer_windows: int = LONGER_LYAPUNOV_WINDOWS, longer_record_revolutions: float = LONGER_RECORD_REVOLUTIONS):
        self.case, self.engine, self.newton_tol, self.keep = case, engine, newton_tol, keep
        self.angles = np.asarray(angles, float).copy()
        self.lyapunov_revolutions, self.lyapunov_windows = float(lyapunov_revolutions), int(lyapunov_windows)
        self.lyapunov_sigmas = float(lyapunov_sigmas)
        if not 0 < longer_revolutions <= longer_record_revolutions or int(longer_windows) < 2:
            raise ValueError(f"EngineOrbits: longer_revolutions {longer_revolutions} must be in (0, longer_record_revolutions "
                             f"= {longer_record_revolutions}] and longer_windows {longer_windows} >= 2")
        self.longer_revolutions, self.longer_windows = float(longer_revolutions), int(longer_windows)
        self.longer_record_revolutions = float(longer_record_revolutions)
        self._systems: dict = {}
        self._settled: dict = {}
        self._longer: dict = {}
        self._last = None  # the last flow: (rpm, x, Phi(x), its LinkTrajectory), for the tangent's replays
        self._tape = None  # the last replayed flow's Linearisation: a buffer the next flow's replays reuse
        for system in built:
            self._systems[float(system.rpm)] = system

    def system(self, rpm):
        """The system at ``rpm`` (:func:`~.system.build_system`)."""
        key = float(rpm)
        if key not in self._systems:
            like = next(reversed(self._systems.values())) if self._systems else None
            system = build_system(self.case, key, engine=self.engine, like=like)
            if len(self._systems) >= self.keep:
                self._systems.pop(next(iter(self._systems)))
            self._systems[key] = system
        return self._systems[key]

    def settled(self, rpm):
        """The time integration at ``rpm`` from the static equilibrium, run by the study's settling
        test (:func:`~.operating_point.run_operating_point`) and on to the next whole forcing period,
        and the largest Lyapunov exponent of the state there (a copy runs it):
        ``(state, verdict, LyapunovEstimate)``, kept per speed; ``(None, "diverged: ...", None)``
        where the integration diverges."""
        from .lyapunov import largest_lyapunov_exponent
        from .operating_point import run_operating_point
        from .state import start_state
        from .system import SimulationError

        key = float(rpm)
        if key not in self._settled:
            system = self.system(key)
            try:
                rec, state = run_operating_point(system, start_state(system))
            except SimulationError as exc:
                self._settled[key] = (None, f"diverged: {exc}", None)
                return self._settled[key]
            per = forcing_period_steps(system)
            done = int(round(state.t / system.dt))
            advance(system, state, (-done) % per)
            lyap = largest_lyapunov_exponent(system, state.copy(), revolutions=self.lyapunov_revolutions,
                                             windows=self.lyapunov_windows, newton_tol=self.newton_tol)
            self._settled[key] = (state, rec.settling.verdict, lyap)
        return self._settled[key]

    def settled_if_run(self, rpm):
        """:meth:`settled` at ``rpm`` if it was run, else None (nothing is run)."""
        return self._settled.get(float(rpm))

    def longer_test(self, rpm):
        """A longer look at the settled state at ``rpm`` (:meth:`settled`; None where it diverged),
        for a speed that neither shooting nor the first exponent decides (:class:`LongerTest`): on
        a copy, the largest Lyapunov exponent over ``longer_revolutions`` in ``longer_windows``
        windows (renormalised once a revolution), and the case's recorded nodes over
        ``longer_record_revolutions`` from the same start (that run and a plain one after it),
        with their power off the forcing period's harmonics. Kept per speed."""
        from ..analysis.signals import off_harmonic_line
        from .lyapunov import largest_lyapunov_exponent

        key = float(rpm)
        if key not in self._longer:
            state = self.settled(key)[0]
            if state is None:
                return None
            system = self.system(key)
            dofs = [(node, d) for node in self.case.record_nodes for d in ("x", "y")]
            st = state.copy()
            parts = []
            lyap = largest_lyapunov_exponent(system, st, revolutions=self.longer_revolutions,
                                             windows=self.longer_windows, renormalise_steps=system.steps_per_revolution,
                                             newton_tol=self.newton_tol, rec_dofs=dofs,
                                             on_run=lambda run: parts.append(run.rec_q.copy()))
            done = sum(len(p) for p in parts)
            rest = int(round(self.longer_record_revolutions * system.steps_per_revolution)) - done
            if rest > 0:
                parts.append(advance(system, st, rest, dofs).rec_q)
            q = np.concatenate(parts)
            period = forcing_period_steps(system) * system.dt
            lines = {dof: off_harmonic_line(q[:, i], system.dt, period) for i, dof in enumerate(dofs)}
            self._longer[key] = LongerTest(lyap, lines, len(q) / system.steps_per_revolution)
        return self._longer[key]

    def restart(self, rpm):
        """A start for shooting at ``rpm`` of its own (:attr:`rotorstudy.orbits.OrbitProblem.restart_at`):
        the settled state, or None where its largest Lyapunov exponent is positive (no periodic
        orbit attracts it); with a note of the verdict and the exponent."""
        state, verdict, lyap = self.settled(rpm)
        if state is None:
            return None, f"no start: the time integration {verdict}"
        said = (f"settled time integration {verdict}; largest Lyapunov exponent {lyap.exponent:.3g} +- "
                f"{lyap.standard_error:.2g} 1/s at {lyap.steps_per_revolution} steps per revolution")
        if lyap.positive(self.lyapunov_sigmas):
            return None, f"no periodic orbit attracts: chaotic ({said})"
        return np.concatenate([state.q, state.v]), said

    def flow(self, x, rpm):
        """The flow map over the forcing period at ``rpm`` (:func:`engine_flow`), keeping the run's
        link trajectory for :meth:`tangent` (the last run only); NaN where the run from ``x``
        diverges (a trial point of shooting outside the physics: an SFD ring through its
        clearance), which shooting takes as a worse residual."""
        from .system import SimulationError

        system = self.system(rpm)
        x = np.asarray(x, float)
        st = section_state(system, x, self.angles)
        try:
            run = advance(system, st, forcing_period_steps(system), newton_tol=self.newton_tol, keep_links=True)
        except SimulationError:
            self._last = None
            return np.full(2 * system.n, np.nan)
        phi = np.concatenate([st.q, st.v])
        self._last = (float(rpm), x.copy(), phi, run.links)
        return phi.copy()

    def tangent(self, x, V, rpm):
        """``(Phi(x), V dPhi/dx^T)`` at ``rpm``, as :func:`engine_flow_jvp` gives it, with the
        tangent replayed along the last flow when that was from ``x`` (the products of one Newton
        update, or of the multipliers, share their base point): the vectors' cost alone, no link
        solve (:func:`~.stepping.replay_tangent`; the same numbers)."""
        from .stepping import replay_tangent

        x = np.asarray(x, float)
        last = self._last
        if last is None or last[0] != float(rpm) or not np.array_equal(last[1], x):
            self.flow(x, rpm)
        _, _, phi, trajectory = self._last
        system = self.system(rpm)
        dq, dv, da = section_tangent(system, x, self.angles, V)
        # one tape, reused from base point to base point: only the last flow is ever replayed
        replay_tangent(system, trajectory, (dq, dv, da), tape=self._tape)
        self._tape = trajectory.tape
        return phi.copy(), np.hstack([dq, dv])

    def problem(self, restart: bool = True) -> OrbitProblem:
        """The :class:`~rotorstudy.orbits.OrbitProblem`: :meth:`flow`, its exact tangent
        (:meth:`tangent`), the scale and, with ``restart``, :meth:`restart`."""
        return OrbitProblem(flow_at=self.flow, scale_at=lambda x, rpm: engine_scale(self.system(rpm), x),
                            tangent_at=self.tangent, restart_at=self.restart if restart else None)


def engine_problem(case, angles, engine=None, newton_tol: float = FLOW_NEWTON_TOL, keep: int = 8,
                   restart: bool = False) -> OrbitProblem:
    """The periodic orbits of ``case`` along the reference speed (rpm) through the section where
    the spools are at ``angles``, as an :class:`~rotorstudy.orbits.OrbitProblem`
    (:class:`EngineOrbits`; with ``restart``, a start of its own at each speed)."""
    return EngineOrbits(case, angles, engine=engine, newton_tol=newton_tol, keep=keep).problem(restart)


def orbit_record(system, angles, x, dofs, velocities: bool = False):
    """The displacements ``dofs`` (``(node, direction)`` pairs) at every step of one forcing
    period of the orbit through ``x`` at the section where the spools are at ``angles``:
    shape (steps, len(dofs)); with ``velocities``, ``(q, v)``."""
    run = advance(system, section_state(system, x, angles), forcing_period_steps(system), dofs)
    return (run.rec_q, run.rec_v) if velocities else run.rec_q


__all__ = ["EngineOrbits", "LongerTest", "engine_problem", "engine_flow", "engine_flow_jvp", "engine_scale", "forcing_period_steps",
           "orbit_record", "section_state", "section_tangent", "FLOW_NEWTON_TOL"]
