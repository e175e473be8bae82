"""Run one operating point: static start, a transient that ends when the motion has settled, a record.

Time and angles
    A :class:`State` carries the time and the angle of every spool. The
    integrator turns each spool from its angle at the start of a call, so a
    run continued at another speed (a sweep) keeps every forcing phase
    continuous: the unbalances, the bearing cages and the blades go on from
    where they were, as in a real run-up.

Settling (:func:`run_operating_point`)
    The motion is integrated in slices and the recorded nodes' motion over a
    *window* of whole forcing periods is compared with the window that ended a
    *lag* earlier. The lag is at least the decay time ``tau`` of the
    least-damped mode of the linearised engine at that speed
    (:func:`~rotorstudy.solver.linearised.decay_time`), so a transient that
    is still decaying cannot look settled: over ``tau`` it changes by at
    least ``1 - 1/e`` of itself, and a residual below ``settle_tolerance``
    (relative to the node's peak-to-peak) bounds what is left of it by
    ``1.6 settle_tolerance``. The lag is also at least the record length
    less one window, so the whole record lies after the compared windows'
    start, and it grows to a quarter of the time spent at the speed, so a
    transient slower than the linearisation says (a passage near a fold)
    must repeat over a span that grows with it. The verdict is one of
    ``VERDICTS``: *settled* (both residuals below the tolerance at two
    successive tests), *steady_irregular* (above it, but stopped changing and
    without drift over at least the last half of the run: :func:`drifting`)
    or *unsettled* (the cap ``max_transient_revolutions`` reached first): it
    is recorded and classified like any other, and marked.

Chaos test
    Where the decay time is so long that the stationarity test could give its
    verdict only after the cap (its first chance is two decay times after the
    first test), the run would otherwise go to the cap. There the largest
    Lyapunov exponent of the state is measured with the exact tangent, after
    ``chaos_test_after_revolutions`` at the speed and over
    ``chaos_test_revolutions`` (:mod:`.lyapunov`); the verdict is
    *chaotic_state* when it is positive beyond ``chaos_test_sigmas`` standard
    errors and the recorded nodes do not repeat over whole forcing periods to
    the tolerance, and the record is the whole record after the test's start.
    A slow transient towards a periodic or quasi-periodic motion cannot pass
    it: that has a negative or zero exponent, however slowly it decays. It
    says the state is chaotic, not that its statistics are stationary: a
    chaotic motion whose amplitude still drifts passes, and the record's
    peak-to-peak is then a sample of it (on three 10 um speeds it differed
    from one after about 1300 revolutions by up to 56 %, against up to 22 %
    for a record at the 400-revolution cap; README). Otherwise the run goes
    on as without the test (the exponent and its error are kept per speed
    either way).

Record
    The last ``max(record_revolutions, record_forcing_periods * T_F)``
    revolutions, ``T_F`` the forcing period
    (:meth:`~rotorstudy.solver.system.System.forcing_period`), rounded up to
    whole forcing periods, so that a response of period ``n T_F`` with
    ``n < record_forcing_periods`` can be seen to repeat.
"""
from __future__ import annotations

import math
from typing import NamedTuple
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..analysis.regimes import VERDICTS
from .generalized_alpha import (BOUND_EXCEEDED, NEWTON_FAILED, NONFINITE, OK, SFD_CONTACT, LinearStructure, LinkTable,
                                Loads, NewtonOptions, Recording, scheme, generalized_alpha_run)
from .tangent import Tangent, linearisation_tape, no_tangent, tangent_replay, zero_loads
from .case import MAX_RECORD_REVOLUTIONS, CaseError
from .system import SimulationError, System, static_equilibrium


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

    def describe(self) -> str:
        """The verdict in words, for messages."""
        return {"settled": f"settled (repeats to {self.residual:.2g} of the peak-to-peak)",
                "steady_irregular": f"steady but irregular (statistics stationary; residuals {self.residual:.2g} / "
                                    f"{self.statistics_residual:.2g} of the peak-to-peak stay above the tolerance)",
                "unsettled": "NOT settled (transient cap reached; the record is marked)",
                "chaotic_state": f"chaotic state (largest Lyapunov exponent {self.lyapunov_exponent:.3g} +- "
                           f"{self.lyapunov_standard_error:.2g} 1/s, positive beyond the test's errors)"}[self.verdict]

    @property
    def settled(self) -> bool:
        """The motion repeats over the lag to the tolerance (the verdict ``settled``)."""
        return self.verdict == "settled"

    def as_attrs(self) -> dict:
        out = {k: (v if isinstance(v, str) else int(v) if isinstance(v, (bool, int)) else float(v))
               for k, v in self.__dict__.items()}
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


_REASONS = {
    NONFINITE: "the response became non-finite (NaN or overflow)",
    SFD_CONTACT: "an SFD ring reached the damper clearance (eccentricity ratio {eps:.4f} >= limit)",
    BOUND_EXCEEDED: "a link displacement exceeded its physical bound (bound_factor x clearance or gap)",
    NEWTON_FAILED: "the Newton iteration on the link forces did not converge",
}


class Advanced(NamedTuple):
    """What :func:`advance` returns: the recorded displacements and velocities (steps x DOFs),
    the Newton updates per step, the largest SFD eccentricity ratio of the call, per recorded
    step the largest of that step, the work done (:data:`WORK_COUNTS` -> count) and, if asked
    for, the run's :class:`LinkTrajectory` (else None)."""

    rec_q: np.ndarray
    rec_v: np.ndarray
    newton_per_step: float
    eps_peak: float
    rec_eps: np.ndarray
    work: dict
    links: "LinkTrajectory | None" = None


@dataclass
class LinkTrajectory:
    """A run's start ``(t, q, v, angles)`` and every step's converged link coordinates and their
    predictors (``rows``: steps, 3 x 2L; block order of the links): what :func:`replay_tangent`
    needs to carry tangent vectors along the run without running it again; ``tape``, the steps'
    linearisations, made by the first replay (:class:`~.tangent.Linearisation`; None before)."""

    t: float
    q: np.ndarray
    v: np.ndarray
    angles: np.ndarray
    rows: np.ndarray
    tape: object = None


#: the work counters of a run (steps, Newton updates, link-force evaluations, factorizations)
WORK_COUNTS = ("steps", "newton_updates", "link_evaluations", "factorizations")


def _run_inputs(system: System, angles):
    """The kernel's structure, loads and link table for a run whose spools start at ``angles``
    (rad), and its structure and loads without loads (what tangent vectors see)."""
    sa = system.step_arrays
    L = system.links
    angle0 = np.asarray(angles, float)
    exc_phase = system.exc_phase + angle0[system.exc_spool]
    linear = LinearStructure(sa["h_ptr"], sa["h_idx"], sa["h_val"], sa["a_val"], sa["blk_start"], sa["blk_inv"],
                             sa["blk_hist"], sa["q_force"])
    loads = Loads(sa["f_const"], sa["exc_dofs"], system.exc_amp, system.exc_omega, exc_phase, sa["exc_cols"])
    links = LinkTable(sa["dof_a"], sa["dof_b"], sa["PT"], sa["p_ranges"], sa["S"], L.kinds, L.params, system.omegas,
                      angle0, L.dirs, L.bound)
    return linear, loads, links


def _tangent_in(system: System, tangent, m2: int) -> Tangent:
    """``(dq, dv, da)`` (k, n; assembly order) as the kernel's :class:`~.tangent.Tangent` (block order)."""
    perm = system.step_arrays["perm"]
    dq, dv, da = (np.ascontiguousarray(np.atleast_2d(d)[:, perm]) for d in tangent)
    return Tangent(dq, dv, da, np.zeros((dq.shape[0], m2)), np.zeros_like(dq))


def _tangent_out(system: System, tan: Tangent, tangent) -> None:
    """The kernel's vectors back into the caller's ``(dq, dv, da)``, in place."""
    perm = system.step_arrays["perm"]
    for mine, theirs in zip((tan.dq, tan.dv, tan.da), tangent):
        np.atleast_2d(theirs)[:, perm] = mine


def advance(system: System, state: State, n_steps: int, rec_dofs=None, newton_tol: float | None = None,
            tangent=None, keep_links: bool = False) -> Advanced:
    """Integrate ``n_steps`` from ``state`` (in place), recording ``rec_dofs`` every step.

    ``newton_tol`` (m) tightens the link solve's tolerance below the case's for this call: for
    differences of nearby trajectories (shooting, Lyapunov exponents), which the solver's own
    convergence error would otherwise swamp. ``tangent``: ``(dq, dv, da)``, arrays (k, n) of k
    tangent vectors at ``state`` (assembly order), advanced in place by the exact tangent of
    the steps (:mod:`.tangent`). ``keep_links``: also return the run's
    :class:`LinkTrajectory` (3 x 2L numbers a step), from which :func:`replay_tangent` carries
    tangent vectors along this run later. Returns an :class:`Advanced`.

    The kernel runs in local time from 0 with the spools starting at
    ``state.angles``; the state's time and angles move on by ``n_steps dt``.

    Raises
    ------
    SimulationError
        On divergence, naming the case and the speed.
    """
    sa = system.step_arrays
    integ = system.case.integration
    rec_idx = np.zeros(0, dtype=np.int64) if rec_dofs is None else sa["where"][system.assembly.dofs.indices(rec_dofs)]
    n_rec = n_steps if rec_dofs is not None else 0
    rec_q = np.zeros((n_rec, len(rec_idx)))
    rec_v = np.zeros((n_rec, len(rec_idx)))
    rec_eps = np.zeros(n_rec)
    perm = sa["perm"]
    m2 = sa["dof_a"].shape[0]
    start = LinkTrajectory(state.t, state.q.copy(), state.v.copy(), np.asarray(state.angles, float).copy(),
                           np.empty((int(n_steps) if keep_links else 0, 3 * m2)))
    q, v, a = state.q[perm], state.v[perm], state.a[perm]  # block order (set_time_step)
    linear, loads, links = _run_inputs(system, state.angles)
    record = Recording(rec_idx, 1 if rec_dofs is not None else 0, rec_q, rec_v, rec_eps, start.rows)
    tol = integ.newton_tol if newton_tol is None else min(integ.newton_tol, float(newton_tol))
    if tangent is None:  # no vectors: the run never reads the loads they would see
        tan, linear0, loads0 = no_tangent(q.shape[0], m2), linear, loads
    else:
        tan = _tangent_in(system, tangent, m2)
        linear0, loads0 = zero_loads(linear, loads)
    status, done, newton, eps_peak, evaluations, factorizations = generalized_alpha_run(
        q, v, a, 0.0, system.dt, int(n_steps), sa["rho_inf"], linear, loads, links, record,
        NewtonOptions(float(tol), int(integ.newton_max)), tan, linear0, loads0)
    state.q[perm], state.v[perm], state.a[perm] = q, v, a
    if tangent is not None:
        _tangent_out(system, tan, tangent)
    work = dict(zip(WORK_COUNTS, (int(done), int(newton), int(evaluations), int(factorizations))))
    if status == OK and eps_peak >= float(integ.sfd_eps_limit):
        status = SFD_CONTACT
    if status != OK:
        t_fail = state.t + done * system.dt
        reason = _REASONS[status].format(eps=eps_peak)
        if status == NEWTON_FAILED:
            reason += (f" within integration.newton_max = {int(integ.newton_max)} updates to integration.newton_tol = "
                       f"{float(tol):g} m (allowed: newton_max 1-1000; the default 30 converges "
                       "where the physics does)")
        raise SimulationError(f"{system.describe()}: diverged at t = {t_fail:.6g} s: {reason}")
    state.t += n_steps * system.dt
    state.angles = state.angles + system.omegas * (n_steps * system.dt)
    return Advanced(rec_q, rec_v, newton / max(n_steps, 1), eps_peak, rec_eps, work, start if keep_links else None)


def replay_tangent(system: System, trajectory: LinkTrajectory, tangent, tape=None) -> None:
    """Carry the tangent vectors ``tangent = (dq, dv, da)`` (k, n; assembly order; at the
    trajectory's start, in place) along the run that kept ``trajectory`` (:func:`advance` with
    ``keep_links``): the same numbers as carrying them along that run, at the cost of the
    tangent alone (no link solve; the first replay also linearises each step and keeps it,
    8 (2L)^2 + 64 L bytes a step, which the later ones read back). ``tape``: a
    :class:`~.tangent.Linearisation` of the same size to reuse for that (a run's tape is
    hundreds of MB at fine steps: allocating one per run costs its page faults), else one is
    allocated."""
    sa = system.step_arrays
    perm = sa["perm"]
    m2 = sa["dof_a"].shape[0]
    linear, loads, links = _run_inputs(system, trajectory.angles)
    linear0, loads0 = zero_loads(linear, loads)
    tan = _tangent_in(system, tangent, m2)
    sc = scheme(system.dt, sa["rho_inf"])
    steps = trajectory.rows.shape[0]
    if trajectory.tape is None:
        if tape is not None and tape.response.shape == (steps, m2, m2) and tape.kmat.shape[1] == system.links.n:
            tape.filled[0] = False
            trajectory.tape = tape
        else:
            trajectory.tape = linearisation_tape(steps, m2, system.links.n)
    tangent_replay(trajectory.q[perm], trajectory.v[perm], sc, steps, linear0, loads0, links, trajectory.rows,
                   trajectory.tape, tan)
    _tangent_out(system, tan, tangent)


@dataclass
class _Plan:
    """Lengths of one operating point's run, in time steps."""

    window: int
    lag: int
    record: int
    check: int
    decay: int  # decay time of the least-damped linearised mode
    min_transient: int
    max_transient: int
    lag_unit: int  # the lag is a whole number of these (steps)
    settling: Settling
    chaos_start: int = -1  # steps at the speed when the chaos test starts (-1: no test at this speed)
    chaos_steps: int = 0  # steps of the chaos test's exponent (its tangent carried along)

    @property
    def first(self) -> int:
        """Recorded steps before the first steady-state test: its two windows a lag apart, and
        the record."""
        return max(self.record, self.lag + self.window)

    def lag_at(self, done: int) -> int:
        """The lag of a test after ``done`` steps at this speed: the planned one, grown to
        ``done / LAG_GROWTH`` (whole lag units) while the run goes on, so that the longer a
        transient has lasted, the longer the span over which the motion must repeat
        (a slow passage near a fold shows as a change over it)."""
        grown = self.lag_unit * math.ceil(done / LAG_GROWTH / self.lag_unit - 1e-9)
        return max(self.lag, min(grown, self.max_lag))

    def test_steps(self):
        """The steps done at the speed at each steady-state test of :func:`run_operating_point`,
        in order, up to the cap, when the chaos test (if planned) does not end the run: the
        first after ``min_transient`` (and the chaos test) when the record and the lag are
        filled, then one every ``check`` steps."""
        recorded = self.chaos_start - self.min_transient + self.chaos_steps if self.chaos_start >= 0 else 0
        done = self.min_transient + (self.first if recorded < self.first else recorded + self.check)
        while True:
            yield done
            if done - self.record >= self.max_transient:
                return
            done += self.check

    def least_steps(self, verdict: str) -> int:
        """The fewest steps at the speed after which :func:`run_operating_point` can end with
        ``verdict``: the test's own minimum, which a motion at its steady state from the speed's
        first step reaches (a transient adds to it). Settled: its residuals pass at the first
        two tests; steady_irregular: residuals above the tolerance that never change and window
        levels that never move, given to :func:`_verdict` at every test; chaotic_state: the chaos
        test and the record after its start; unsettled: the cap. -1 where the plan cannot give
        the verdict (chaotic_state without a chaos test, steady_irregular before the cap)."""
        if verdict == "chaotic_state":
            return self.chaos_start + max(self.record, self.chaos_steps) if self.chaos_start >= 0 else -1
        if verdict not in ("settled", "steady_irregular", "unsettled"):
            raise ValueError(f"verdict {verdict!r}: allowed: one of {', '.join(VERDICTS)}")
        # residuals of 0 (pass) or 1 (fail) against a tolerance between them; levels that never move
        residual = 0.0 if verdict == "settled" else 1.0
        level = np.zeros(1)
        tests = []
        done = -1
        for done in self.test_steps():
            if verdict != "unsettled" and done - self.record >= self.min_transient:
                if _verdict(tests, done, residual, residual, level, self, 0.5) == verdict:
                    return done
            tests.append((done, residual, residual, level))
        return done if verdict == "unsettled" else -1

    @property
    def max_lag(self) -> int:
        return max(self.lag, self.lag_unit * math.ceil((self.max_transient + self.record) / LAG_GROWTH
                                                       / self.lag_unit - 1e-9))


def forcing_period_revolutions(system: System) -> float:
    """The forcing period in reference revolutions if it is at most the case's
    ``max_forcing_period_revolutions``, else NaN (then treated as having none)."""
    forcing = system.forcing_period()
    limit = float(system.case.integration.max_forcing_period_revolutions)
    return float(forcing) if forcing is not None and float(forcing) <= limit else float("nan")


def record_lengths(system: System) -> tuple:
    """``(window, record)`` in reference revolutions: the steady-state test's window and the
    record, both whole forcing periods (see the module docstring)."""
    integ = system.case.integration
    t_f = forcing_period_revolutions(system)
    unit = t_f if np.isfinite(t_f) else 1.0
    window = unit * np.ceil(float(integ.settle_window_revolutions) / unit - 1e-9)
    record = unit * np.ceil(max(float(integ.record_revolutions),
                                (int(integ.record_forcing_periods) * t_f) if np.isfinite(t_f) else 0.0)
                            / unit - 1e-9)
    return float(window), float(record)


def settling_plan(system: System, max_transient_revolutions=None, decay_time=None) -> _Plan:
    """Window, lag, record and limits of :func:`run_operating_point` for this system (see the module docstring).

    The lag is a whole number of ``lcm(1..n) T_F`` (``n = record_forcing_periods - 1``,
    the longest period the record can show), so that a response of any such period
    repeats exactly over it, and at least the decay time (when the linearised engine has one)
    and the record less one window.
    """
    from .linearised import decay_time as linearised_decay_time
    from .lyapunov import window_steps

    integ = system.case.integration
    n_rev = system.steps_per_revolution
    t_f = forcing_period_revolutions(system)
    window, record = record_lengths(system)
    if record > MAX_RECORD_REVOLUTIONS:
        raise CaseError(
            f"{system.case.source_path}: integration.record_forcing_periods: {integ.record_forcing_periods} "
            f"forcing periods of {t_f:g} revolutions make a record of {record:g} revolutions; allowed: at most "
            f"{MAX_RECORD_REVOLUTIONS} (fewer periods, or a lower max_forcing_period_revolutions)")
    n_period = int(integ.record_forcing_periods) - 1
    lag_unit = float(math.lcm(*range(1, n_period + 1)) * t_f) if np.isfinite(t_f) else 1.0
    tau = linearised_decay_time(system) if decay_time is None else decay_time
    revs_per_second = system.reference_omega / (2 * np.pi)
    max_tr = float(integ.max_transient_revolutions if max_transient_revolutions is None
                   else max_transient_revolutions)
    if np.isfinite(tau):
        tau_revs = min(tau * revs_per_second, max_tr + record)
    elif tau < 0:  # a growing mode (-inf): no verdict before it has grown (or diverged)
        tau_revs = max_tr + record
    else:
        # an undamped linearised mode (a rotor floating in its clearance without gravity: no
        # contact at the static equilibrium, so no stiffness there) says nothing of the
        # transient; the lag then comes from the run alone (it grows to a quarter of it)
        tau_revs = 0.0
    lag = lag_unit * np.ceil(max(record - window, tau_revs, 1.0) / lag_unit - 1e-9)
    steps = lambda revs: int(round(revs * n_rev))  # noqa: E731
    check = max(1, steps(window) // 3)
    plan = _Plan(window=steps(window), lag=steps(lag), record=steps(record), check=check,
                 decay=max(check, steps(tau_revs)),
                 min_transient=steps(float(integ.min_transient_revolutions)), max_transient=steps(max_tr),
                 lag_unit=max(1, steps(lag_unit)),
                 settling=Settling(verdict="unsettled", transient_revolutions=0.0, residual=float("nan"),
                                   statistics_residual=float("nan"), decay_time=float(tau), lag_revolutions=float(lag),
                                   window_revolutions=float(window), forcing_period_revolutions=t_f,
                                   time_step=float(system.dt), steps_per_revolution=int(n_rev)))
    # the chaos test, where the stationarity test cannot end the run before the cap: its first
    # possible steady_irregular verdict is two horizons (decay times) after the first test
    start = max(plan.min_transient, steps(float(integ.chaos_test_after_revolutions)))
    cap = plan.max_transient + plan.record
    if (float(integ.chaos_test_revolutions) > 0 and plan.min_transient + plan.first + 2 * plan.decay > cap
            and start + steps(float(integ.chaos_test_revolutions)) + plan.record <= cap):
        plan.chaos_start = start
        plan.chaos_steps = int(integ.chaos_test_windows) * window_steps(
            float(integ.chaos_test_revolutions), n_rev, int(integ.chaos_test_windows), n_rev)
    return plan


def _window_levels(q: np.ndarray, n_nodes: int) -> np.ndarray:
    """The window's maximum, minimum and mean of each coordinate, relative to each node's
    peak-to-peak in it (flattened): what :func:`drifting` fits a line through."""
    a = window_statistics(q)
    scale = np.maximum((a[0] - a[1]).reshape(n_nodes, -1).max(axis=1), 1e-300)
    return (a.reshape(3, n_nodes, -1) / scale[None, :, None]).ravel()


def window_statistics(q: np.ndarray) -> np.ndarray:
    """Maximum, minimum and mean over time of each column of ``q``: shape (3, n_columns)."""
    return np.stack([q.max(axis=0), q.min(axis=0), q.mean(axis=0)])


def settle_residuals(history: np.ndarray, window: int, lag: int, n_nodes: int) -> tuple:
    """The two steady-state measures of the end of ``history`` (time first, x and y per node).

    Returns
    -------
    (orbit, statistics)
        ``orbit``: ``max |q(t) - q(t - lag)|`` over the last ``window`` samples;
        ``statistics``: the largest change of the maximum, minimum and mean of
        each coordinate between that window and the one ``lag`` earlier. Both
        relative to each node's peak-to-peak in the last window (the larger of
        its ``x`` and ``y`` ranges).
    """
    end = history.shape[0]
    recent = history[end - window:]
    earlier = history[end - window - lag:end - lag]
    a = window_statistics(recent)
    b = window_statistics(earlier)
    scale = np.maximum((a[0] - a[1]).reshape(n_nodes, -1).max(axis=1), 1e-300)
    orbit = np.abs(recent - earlier).max(axis=0).reshape(n_nodes, -1).max(axis=1) / scale
    stats = np.abs(a - b).max(axis=0).reshape(n_nodes, -1).max(axis=1) / scale
    return float(orbit.max()), float(stats.max())


@njit(cache=True)
def settle_measures(history, window, lag, n_nodes, level):
    """:func:`settle_residuals` and the last window's levels (:func:`_window_levels`) in one
    pass over ``history`` (time first, x and y per node), the kernel of the steady-state test.

    The same numbers to the bit: the maximum, minimum and mean of each column accumulated
    row by row, in NumPy's order for a reduction along axis 0 of a C-ordered array (its
    readable twins above; tests/test_steady_state.py). 30-50 times faster than them on a
    window of 7680 samples and four columns, where the NumPy reductions along a short inner
    axis cost about as much as the steps between two tests (README, Speed).

    Returns ``(orbit, statistics)`` and writes the levels into ``level`` (3 x columns:
    maximum, minimum, mean, each over its node's peak-to-peak); NaN for both and the levels
    if a sample is not finite.
    """
    end = history.shape[0]
    nc = history.shape[1]
    per = nc // n_nodes
    r0 = end - window
    e0 = end - window - lag
    # rows 0-2: the recent window's max, min, sum; 3-5: the earlier one's; 6: max |recent - earlier|
    acc = np.empty((7, nc))
    for j in range(nc):
        x = history[r0, j]
        y = history[e0, j]
        acc[0, j] = x
        acc[1, j] = x
        acc[2, j] = x
        acc[3, j] = y
        acc[4, j] = y
        acc[5, j] = y
        acc[6, j] = abs(x - y)
    for i in range(1, window):
        rec = history[r0 + i]
        ear = history[e0 + i]
        for j in range(nc):
            x = rec[j]
            y = ear[j]
            if x > acc[0, j]:
                acc[0, j] = x
            if x < acc[1, j]:
                acc[1, j] = x
            acc[2, j] += x
            if y > acc[3, j]:
                acc[3, j] = y
            if y < acc[4, j]:
                acc[4, j] = y
            acc[5, j] += y
            d = abs(x - y)
            if d > acc[6, j]:
                acc[6, j] = d
    finite = True
    for j in range(nc):
        acc[2, j] /= window
        acc[5, j] /= window
        finite = finite and np.isfinite(acc[2, j]) and np.isfinite(acc[5, j])
    if not finite:
        level[:] = np.nan
        return np.nan, np.nan
    orbit = 0.0
    stats = 0.0
    for nd in range(n_nodes):
        scale = 0.0
        d_orbit = 0.0
        d_stats = 0.0
        for j in range(nd * per, (nd + 1) * per):
            scale = max(scale, acc[0, j] - acc[1, j])
            d_orbit = max(d_orbit, acc[6, j])
            d_stats = max(d_stats, abs(acc[0, j] - acc[3, j]), abs(acc[1, j] - acc[4, j]), abs(acc[2, j] - acc[5, j]))
        scale = max(scale, 1e-300)
        orbit = max(orbit, d_orbit / scale)
        stats = max(stats, d_stats / scale)
        for k in range(3):
            for j in range(nd * per, (nd + 1) * per):
                level[k * nc + j] = acc[k, j] / scale
    return orbit, stats


#: a residual above the tolerance has stopped changing when it stays within this factor of its
#: values two to four decay times earlier: above DECAY_RATIO x their smallest (a transient
#: decaying at the linearised rate falls to 1/e^2 of every earlier value, and one up to nine times
#: slower, as transients near a resonance of the nonlinear engine are, still to 0.8), below their
#: largest / DECAY_RATIO (one that grows, such as an instability setting in, rises past it);
#: irregular motion fluctuates within that band
DECAY_RATIO = 0.8


#: the lag of the steady-state test grows to the steps done at the speed over this (see _Plan.lag_at)
LAG_GROWTH = 4

#: the stationarity test's horizon is at least the steps done at the speed over this (see
#: run_operating_point): it then looks at the last half of the run
STATIONARY_FRACTION = 8

#: the window statistics drift when a least-squares line through them over the last four horizons
#: (decay times, or more) moves by more than this many times their scatter about it (and more than
#: the tolerance):
#: a slow passage (near a fold) is a drift, irregular motion scatters about a level
DRIFT_RATIO = 3.0


def drifting(times, statistics, tol: float) -> bool:
    """Whether the window statistics (rows: one test each; columns: each coordinate's maximum,
    minimum and mean over its window, relative to the peak-to-peak) drift over ``times``.

    A line is fitted to each column by least squares; a column drifts if the line's change over
    the span exceeds ``DRIFT_RATIO`` times the RMS scatter about it and ``tol``. Fewer than four
    tests cannot tell a level from a drift: then it says drifting.
    """
    t = np.asarray(times, float)
    y = np.asarray(statistics, float)
    if len(t) < 4 or t[-1] <= t[0]:
        return True
    x = t - t.mean()
    slope = (x @ (y - y.mean(axis=0))) / (x @ x)
    fit = y.mean(axis=0) + np.outer(x, slope)
    scatter = np.sqrt(np.mean((y - fit) ** 2, axis=0))
    change = np.abs(slope) * (t[-1] - t[0])
    return bool(np.any((change > DRIFT_RATIO * scatter) & (change > tol)))


class _History:
    """The recorded nodes' last samples, appended in slices: a buffer twice the kept length,
    shifted only when full (amortised constant cost per sample)."""

    def __init__(self, keep: int, width: int):
        self.keep = keep
        self.q = np.zeros((2 * keep, width))
        self.v = np.zeros((2 * keep, width))
        self.eps = np.zeros(2 * keep)
        self.n = 0

    def append(self, q, v, eps):
        m = len(q)
        if m >= self.keep:
            self.q[:self.keep], self.v[:self.keep], self.eps[:self.keep] = q[-self.keep:], v[-self.keep:], eps[-self.keep:]
            self.n = self.keep
            return
        if self.n + m > len(self.eps):
            lo = self.n - (self.keep - m)
            self.q[:self.keep - m], self.v[:self.keep - m], self.eps[:self.keep - m] = \
                self.q[lo:self.n], self.v[lo:self.n], self.eps[lo:self.n]
            self.n = self.keep - m
        self.q[self.n:self.n + m], self.v[self.n:self.n + m], self.eps[self.n:self.n + m] = q, v, eps
        self.n += m

    def last(self, k: int):
        """``(q, v, eps)`` of the last ``k`` samples (views)."""
        lo = self.n - k
        return self.q[lo:self.n], self.v[lo:self.n], self.eps[lo:self.n]


def _stalled(value: float, earlier: list) -> bool:
    """``value`` neither falls below ``DECAY_RATIO`` x the smallest of ``earlier`` nor rises
    above their largest / ``DECAY_RATIO``."""
    return bool(earlier) and DECAY_RATIO * min(earlier) < value < max(earlier) / DECAY_RATIO


def run_operating_point(system: System, state: State | None = None, record_nodes=None,
                        max_transient_revolutions=None, decay_time=None, progress=None) -> tuple:
    """Integrate until the motion has settled, then return the recorded steady state.

    The test (see the module docstring) compares the recorded nodes' motion
    over the last window with the motion one lag earlier, by two residuals
    relative to the peak-to-peak: the *orbit residual* ``max |q(t) - q(t - lag)|``
    (zero for a response that repeats over the lag, which is a whole number
    of the periods the record can show) and the *statistics residual*, the
    change of the window's maximum, minimum and mean. *Settled* when both are
    below ``settle_tolerance`` at this test and at the one before.
    *Steady_irregular* when either stays above it but both have stopped
    changing (within ``DECAY_RATIO`` of the range of their values two to four
    horizons before; the horizon is the decay time, or an eighth of the run
    if that is longer) and the window statistics do not drift over the last
    four horizons (:func:`drifting`): a transient still decaying would have
    fallen against the earlier values, one growing (an instability setting
    in) would have risen, a slow passage near a fold drifts; what stays is
    motion that does not repeat (quasi-periodic, chaotic) or repeats with a
    small irregular part, such as the outer rings rattling inside a 1 um
    bearing clearance, whose level the residual then reports. *Unsettled*
    when neither comes before the cap. *Chaotic_state* where the decay time
    leaves the stationarity test no verdict before the cap and the chaos test
    (module docstring) finds the state's largest Lyapunov exponent positive.

    Parameters
    ----------
    state : State, optional
        Start state (default: static equilibrium under gravity); advanced in place.
    record_nodes : list of int, optional
        Nodes whose ``x`` and ``y`` are recorded (default: the case's record_nodes).
    max_transient_revolutions : float, optional
        Cap of the transient in reference revolutions (default: the case's
        ``integration.max_transient_revolutions``).
    decay_time : float, optional
        Decay time of the least-damped mode, s (default: computed from the
        linearised engine at this speed).
    progress : callable, optional
        Called after every test as ``progress(transient, cap, orbit, statistics)``
        (revolutions so far and at most; the two residuals), and after every test interval
        of the ``min_transient_revolutions`` phase (residuals NaN: no test yet).

    Returns
    -------
    (Record, State)
        The recorded samples with their :class:`Settling`, and the final state
        (for continuation).
    """
    integ = system.case.integration
    tol = float(integ.settle_tolerance)
    nodes = list(system.case.record_nodes if record_nodes is None else record_nodes)
    state = start_state(system) if state is None else state
    plan = settling_plan(system, max_transient_revolutions, decay_time)
    dofs = [(nd, d) for nd in nodes for d in ("x", "y")]
    hist = _History(max(plan.record, plan.max_lag + plan.window), len(dofs))
    newton_total = 0.0
    done = 0
    work = dict.fromkeys(WORK_COUNTS, 0)

    def count(run: Advanced) -> Advanced:
        for k in work:
            work[k] += run.work[k]
        return run

    while done < plan.min_transient:  # in blocks of the test interval, each reported (no test yet)
        n = min(plan.check, plan.min_transient - done)
        count(advance(system, state, n))
        done += n
        if progress is not None:
            progress(done / system.steps_per_revolution, plan.max_transient / system.steps_per_revolution,
                     float("nan"), float("nan"))
    tests = []  # (steps done, orbit residual, statistics residual, window statistics) of every test
    residual = stat_residual = float("nan")
    lag = plan.lag
    verdict = "unsettled"
    recorded = 0
    s = plan.settling
    if plan.chaos_start >= 0:
        recorded, newton, lyap, chaotic = _chaos_test(system, state, plan, done, dofs, hist, count)
        done += recorded
        newton_total += newton
        s.lyapunov_exponent, s.lyapunov_standard_error = lyap.exponent, lyap.standard_error
        if progress is not None:
            progress((done - plan.record) / system.steps_per_revolution,
                     plan.max_transient / system.steps_per_revolution, float("nan"), float("nan"))
        if chaotic:
            verdict = "chaotic_state"
    while verdict != "chaotic_state":
        n = plan.first - recorded if recorded < plan.first else plan.check
        rec_q, rec_v, newton, _, rec_eps, *_ = count(advance(system, state, n, dofs))
        newton_total += newton * n
        done += n
        recorded += n
        hist.append(rec_q, rec_v, rec_eps)
        lag = max(plan.lag, plan.lag_unit * (min(plan.lag_at(done), recorded - plan.window) // plan.lag_unit))
        level = np.empty(3 * len(dofs))
        orbit, stats = settle_measures(hist.last(lag + plan.window)[0], plan.window, lag, len(nodes), level)
        transient = done - plan.record
        if progress is not None:
            progress(max(transient, 0) / system.steps_per_revolution,
                     plan.max_transient / system.steps_per_revolution, orbit, stats)
        found = _verdict(tests, done, orbit, stats, level, plan, tol) if transient >= plan.min_transient else None
        tests.append((done, orbit, stats, level))
        residual, stat_residual = orbit, stats
        if found is not None:
            verdict = found
            break
        if transient >= plan.max_transient:
            break
    s.verdict = verdict
    s.least_steps = plan.least_steps(verdict)
    s.transient_revolutions = (done - plan.record) / system.steps_per_revolution
    s.residual = residual
    s.statistics_residual = stat_residual
    s.lag_revolutions = lag / system.steps_per_revolution
    return _steady_record(system, state, hist, plan.record, dofs, s, newton_total / max(done, 1), work), state


def _chaos_test(system: System, state: State, plan: _Plan, done: int, dofs: list, hist: _History, count) -> tuple:
    """The chaos test of :func:`run_operating_point` from ``done`` steps at the speed: on to
    ``plan.chaos_start``, then the largest Lyapunov exponent of the state over the case's
    ``chaos_test_revolutions`` (:func:`~.lyapunov.largest_lyapunov_exponent`); when it is
    positive beyond ``chaos_test_sigmas`` standard errors, on until a whole record lies after
    the test's start (the record of a chaotic speed). Every step is recorded into ``hist`` and
    its work counted (``count``). Chaotic when the exponent is positive so and the recorded
    nodes do not repeat (:func:`_nodes_do_not_repeat`) at the test's end and again at the
    record's. Returns ``(steps, Newton updates, LyapunovEstimate, chaotic)``."""
    from .lyapunov import largest_lyapunov_exponent

    integ = system.case.integration
    taken = [0, 0]

    def keep(run: Advanced) -> None:
        count(run)
        hist.append(run.rec_q, run.rec_v, run.rec_eps)
        taken[0] += run.work["steps"]
        taken[1] += run.work["newton_updates"]

    if plan.chaos_start > done:
        keep(advance(system, state, plan.chaos_start - done, dofs))
    # renormalised once a revolution: a run of the kernel per renormalisation costs its start-up,
    # and at 1e5 1/s a revolution's growth is still far from overflow
    lyap = largest_lyapunov_exponent(system, state, float(integ.chaos_test_revolutions),
                                     windows=int(integ.chaos_test_windows),
                                     renormalise_steps=system.steps_per_revolution, rec_dofs=dofs, on_run=keep)
    rest = plan.chaos_start + plan.record - (done + taken[0])
    tol = float(integ.settle_tolerance)
    n_nodes = len(dofs) // 2
    chaotic = lyap.positive(float(integ.chaos_test_sigmas)) and _nodes_do_not_repeat(hist, plan, n_nodes, tol)
    if chaotic and rest > 0:
        keep(advance(system, state, rest, dofs))
        chaotic = _nodes_do_not_repeat(hist, plan, n_nodes, tol)
    return taken[0], taken[1], lyap, chaotic


def _nodes_do_not_repeat(hist: _History, plan: _Plan, n_nodes: int, tol: float) -> bool:
    """Whether the recorded nodes' last window differs from the one a lag unit (whole forcing
    periods) earlier by more than the tolerance: a state whose exponent is positive while its
    nodes repeat (the outer rings rattling under a periodic rotor) is left to the steady-state
    test. False when the history is shorter than a lag unit and a window."""
    if hist.n < plan.lag_unit + plan.window:
        return False
    q = hist.last(plan.lag_unit + plan.window)[0]
    orbit, _ = settle_measures(q, plan.window, plan.lag_unit, n_nodes, np.empty(3 * q.shape[1]))
    return orbit > tol


def _verdict(tests: list, done: int, orbit: float, stats: float, level, plan: _Plan, tol: float):
    """The verdict of a test after ``done`` steps, given the tests before it (``(steps done,
    orbit residual, statistics residual, window levels)``), or None to go on: *settled* when
    both residuals pass here and at the test before; *steady_irregular* when they do not pass
    but have stopped changing against the tests two to four horizons back and the window levels
    do not drift over the last four. The horizon is the decay time, or an eighth of the run if
    that is longer (a decay time underestimated, as the centred linearisation does near a fold,
    must not shorten it)."""
    passed = orbit <= tol and stats <= tol
    if passed:
        return "settled" if tests and tests[-1][1] <= tol and tests[-1][2] <= tol else None
    horizon = max(plan.decay, done // STATIONARY_FRACTION)
    span = [(d, o, st, lv) for d, o, st, lv in tests if done - 4 * horizon <= d]
    earlier = [(o, st) for d, o, st, _ in span if d <= done - 2 * horizon]
    if (earlier and (orbit <= tol or _stalled(orbit, [o for o, _ in earlier]))
            and (stats <= tol or _stalled(stats, [st for _, st in earlier]))
            and not drifting([d for d, *_ in span] + [done], [lv for *_, lv in span] + [level], tol)):
        return "steady_irregular"
    return None


def _steady_record(system: System, state: State, hist: _History, n: int, dofs: list, settling: Settling,
                   newton_per_step: float, work: dict) -> Record:
    """The last ``n`` recorded steps, ending at ``state``, as a :class:`Record`."""
    q_rec, v_rec, eps_rec = hist.last(n)
    t_end = state.t
    return Record(t=t_end - system.dt * np.arange(n - 1, -1, -1), dofs=dofs, q=q_rec.copy(), v=v_rec.copy(),
                  t_start=t_end - n * system.dt, angles_start=state.angles - system.omegas * (n * system.dt),
                  newton_per_step=newton_per_step, eps_peak=float(eps_rec.max()) if len(eps_rec) else 0.0,
                  settling=settling, work=work)


def section_clocks(system: System, record: Record) -> dict:
    """For every section of :meth:`System.sections`, the ``(omega, phase)`` such that the
    record's section instants are where ``omega t + phase`` is a whole number of turns
    (the arguments of :func:`rotorstudy.analysis.signals.poincare_section`)."""
    out = {}
    for label, (spool, order) in system.sections().items():
        omega = order * system.omegas[spool]
        phase = order * record.angles_start[spool] - omega * record.t_start
        out[label] = (omega, phase)
    return out
