"""Run one operating point: from a start state (the static equilibrium by default), a transient
that ends when the steady-state test of :mod:`.steady_state` gives its verdict (or its chaos test
does), then the record.
"""
from __future__ import annotations

import numpy as np

from .state import Record, Settling, State, start_state
from .steady_state import SteadyStateTests, _Plan, coordinate_residuals, settle_measures, settling_plan
from .stepping import WORK_COUNTS, Advanced, advance
from .system import System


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
    integ = system.case.integration.steady_state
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
    tests = SteadyStateTests(plan, tol)
    measure = _measures_of(hist, plan.window, len(nodes))
    while verdict != "chaotic_state":
        n = plan.steps_to_next_test(recorded)
        rec_q, rec_v, newton, _, rec_eps, *_ = count(advance(system, state, n, dofs))
        newton_total += newton * n
        done += n
        recorded += n
        hist.append(rec_q, rec_v, rec_eps)
        found, residual, stat_residual, lag = tests.judge(done, recorded, measure)
        transient = done - plan.record
        if progress is not None:
            progress(max(transient, 0) / system.steps_per_revolution,
                     plan.max_transient / system.steps_per_revolution, residual, stat_residual)
        if found is not None:
            verdict = found
            break
        if transient >= plan.max_transient:
            break
    s.verdict = verdict
    chaos_record = not tests.tested and hist.n >= plan.lag_unit + plan.window
    if chaos_record:  # the chaos test's record, compared over one lag unit
        lag = plan.lag_unit
    if tests.tested or chaos_record:
        s.coordinate_residuals = coordinate_residuals(hist.last(lag + plan.window)[0], plan.window, lag, len(nodes))
        s.deciding = deciding_coordinates(s.coordinate_residuals, dofs, tol)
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

    integ = system.case.integration.steady_state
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


def _measures_of(hist: _History, window: int, n_nodes: int):
    """``measure(lag)`` for :meth:`~.steady_state.SteadyStateTests.judge`: the orbit and
    statistics residuals of the recorded nodes' last ``window`` samples in ``hist`` against those
    ``lag`` earlier, and that window's levels (:func:`~.steady_state.settle_measures`)."""
    def measure(lag: int) -> tuple:
        level = np.empty(3 * 2 * n_nodes)
        orbit, stats = settle_measures(hist.last(lag + window)[0], window, lag, n_nodes, level)
        return orbit, stats, level
    return measure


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


def deciding_coordinates(residuals: np.ndarray, dofs: list, tol: float) -> str:
    """The recorded coordinates whose residuals (:func:`~.steady_state.coordinate_residuals`) are
    above the tolerance, largest first, in words: what kept the motion from counting as settled."""
    parts = []
    for row, name in ((0, "orbit"), (1, "statistics")):
        above = [(float(residuals[row, j]), dofs[j]) for j in np.argsort(-residuals[row]) if residuals[row, j] > tol]
        if above:
            parts.append(f"{name} residual above the tolerance at " +
                         ", ".join(f"node {nd} {d} {r:.2g}" for r, (nd, d) in above))
    return "; ".join(parts)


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
