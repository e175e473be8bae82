"""The steady-state test of an operating point's run: its plan (lengths in steps), its measures
and its verdict; :func:`~.operating_point.run_operating_point` runs it.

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
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..analysis.regimes import VERDICTS
from .case import MAX_RECORD_REVOLUTIONS, CaseError
from .state import Settling
from .system import System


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
    min_lag: int = 0  # the least lag whatever the decay time: the record less one window, whole lag units
    chaos_start: int = -1  # steps at the speed when the chaos test starts (-1: no test at this speed)
    chaos_steps: int = 0  # steps of the chaos test's exponent (its tangent carried along)

    @property
    def first(self) -> int:
        """Recorded steps before the first steady-state test: its two windows a lag apart, and
        the record."""
        return max(self.record, self.lag + self.window)

    def lag_at(self, done: int, observed_decay: float = math.inf) -> int:
        """The lag of a test after ``done`` steps at this speed: the planned one, grown to
        ``done / LAG_GROWTH`` (whole lag units) while the run goes on, so that the longer a
        transient has lasted, the longer the span over which the motion must repeat
        (a slow passage near a fold shows as a change over it). Where the run's own residuals
        decay faster than the linearised engine says (``observed_decay``, steps, from
        :func:`observed_decay`; the centred linearisation of an SFD misses the film's damping
        along its orbit), the planned lag is that decay time's instead (whole lag units, at least
        the record less one window), still grown with the run."""
        base = self.lag
        if math.isfinite(observed_decay) and observed_decay < self.decay:
            base = min(self.lag, max(self.min_lag, self.lag_unit * math.ceil(observed_decay / self.lag_unit - 1e-9)))
        return max(base, self.grown_lag(done))

    def grown_lag(self, done: int) -> int:
        """``done / LAG_GROWTH`` in whole lag units, at most :attr:`max_lag`: the least lag of a
        test after ``done`` steps, whatever the decay time."""
        return min(self.lag_unit * math.ceil(done / LAG_GROWTH / self.lag_unit - 1e-9), self.max_lag)

    def least_lag(self, done: int) -> int:
        """The shortest lag a test after ``done`` steps can compare over: the record less one
        window (:attr:`min_lag`), grown with the run (:meth:`grown_lag`); an early test's lag, and
        what :meth:`lag_at` needs where the run's own decay is the shortest."""
        return max(self.min_lag, self.grown_lag(done))

    def is_verdict_test(self, recorded: int, needed: int, decay_seen: bool) -> bool:
        """Whether a test with ``recorded`` steps recorded can give any verdict: the planned lag's
        first test reached, or the run's own decay seen and the lag it needs (``needed``)
        recorded before the last window; otherwise it is an early test (settled, or nothing)."""
        return recorded >= self.first or (decay_seen and needed <= recorded - self.window)

    def horizon(self, done: int) -> int:
        """The stationarity test's horizon after ``done`` steps: the decay time, or an eighth of
        the run if that is longer (:data:`STATIONARY_FRACTION`)."""
        return max(self.decay, done // STATIONARY_FRACTION)

    def steps_to_next_test(self, recorded: int) -> int:
        """Steps from ``recorded`` recorded steps to the next test: every ``check`` steps from the
        planned first test (:attr:`first`: its lag and window recorded) on, and before it, on the
        same grid back to the first point where a record and the least lag are recorded
        (early tests: residuals over a shorter lag, which can say settled but nothing else, and
        show how fast the run itself decays, :func:`observed_decay`)."""
        if recorded >= self.first:
            return self.check
        lo = max(recorded + 1, self.record, self.min_lag + self.window)
        return self.first - max((self.first - lo) // self.check, 0) * self.check - recorded

    def test_points(self):
        """``(steps done at the speed, steps recorded)`` at each steady-state test of
        :func:`~.operating_point.run_operating_point`, early ones included, in order up to the
        cap, when the chaos test (if planned) does not end the run: the schedule of
        :meth:`steps_to_next_test` from the end of ``min_transient`` (or of the chaos test)."""
        recorded = self.chaos_start - self.min_transient + self.chaos_steps if self.chaos_start >= 0 else 0
        done = self.min_transient + recorded
        while True:
            n = self.steps_to_next_test(recorded)
            done += n
            recorded += n
            yield done, recorded
            if done - self.record >= self.max_transient:
                return

    def least_steps(self, verdict: str) -> int:
        """The fewest steps at the speed after which :func:`~.operating_point.run_operating_point`
        can end with ``verdict``: the test's own minimum, which a motion at its steady state from
        the speed's first step reaches (a transient adds to it). The run's own tests
        (:class:`SteadyStateTests`, on the schedule of :meth:`test_points`) given residuals of
        zero (settled: at the second test, early or not, after ``min_transient``);
        steady_irregular: the first test whose rules any residuals could pass
        (:meth:`_least_irregular`, a bound); chaotic_state: the chaos test and the record after
        its start; unsettled: the cap. -1 where the plan cannot give the verdict (chaotic_state
        without a chaos test, steady_irregular before the cap)."""
        if verdict == "chaotic_state":
            return self.chaos_start + max(self.record, self.chaos_steps) if self.chaos_start >= 0 else -1
        if verdict not in ("settled", "steady_irregular", "unsettled"):
            raise ValueError(f"verdict {verdict!r}: allowed: one of {', '.join(VERDICTS)}")
        if verdict == "unsettled":
            return max(done for done, _ in self.test_points())
        if verdict == "steady_irregular":
            return self._least_irregular()
        tests = SteadyStateTests(self, 0.5)
        level = np.zeros(6)  # one node's window levels
        for done, recorded in self.test_points():  # residuals of zero against a tolerance of 0.5
            if tests.judge(done, recorded, lambda lag: (0.0, 0.0, level))[0] == "settled":
                return done
        return -1

    def _least_irregular(self) -> int:
        """The first test at which :meth:`SteadyStateTests.judge` can say steady_irregular for
        some sequence of residuals: a verdict test (its planned lag recorded, or the run's own
        decay seen, which takes four earlier tests in the last half of the run, and the least
        lag grown with the run recorded), after ``min_transient``, with at least three verdict
        tests within four horizons before it (the drift line's four points) and one of them two
        horizons back or more (what the residual must have stalled against). A bound: residuals
        that decay early enough to start the verdict tests and then stall soon enough to pass
        there may not exist, so a run can take more; none can take fewer."""
        seen = []
        judged = []
        for done, recorded in self.test_points():
            decay_seen = sum(1 for d in seen if d >= done // 2) >= MIN_TREND_POINTS
            verdict_test = self.is_verdict_test(recorded, self.least_lag(done), decay_seen)
            if verdict_test and done - self.record >= self.min_transient:
                horizon = self.horizon(done)
                span = [d for d in judged if done - 4 * horizon <= d]
                if len(span) >= MIN_TREND_POINTS - 1 and span[0] <= done - 2 * horizon:
                    return done
            if verdict_test:
                judged.append(done)
            seen.append(done)
        return -1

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
    integ = system.case.integration.steady_state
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

    integ = system.case.integration.steady_state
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
                 min_lag=steps(lag_unit * np.ceil(max(record - window, 1.0) / lag_unit - 1e-9)),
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


def coordinate_residuals(history: np.ndarray, window: int, lag: int, n_nodes: int) -> np.ndarray:
    """Each recorded coordinate's share of the two steady-state measures at the end of
    ``history`` (time first, x and y per node): shape (2, columns), row 0 its orbit residual
    ``max |q(t) - q(t - lag)|`` over the last ``window`` samples, row 1 the largest change of its
    maximum, minimum and mean between that window and the one ``lag`` earlier, both relative to
    its node's peak-to-peak in the last window (the larger of its ``x`` and ``y`` ranges). What
    decided a verdict is the coordinate with the largest (:func:`settle_residuals`)."""
    end = history.shape[0]
    recent = history[end - window:]
    earlier = history[end - window - lag:end - lag]
    a = window_statistics(recent)
    b = window_statistics(earlier)
    scale = np.maximum((a[0] - a[1]).reshape(n_nodes, -1).max(axis=1), 1e-300)
    per_node = np.repeat(scale, history.shape[1] // n_nodes)
    return np.stack([np.abs(recent - earlier).max(axis=0) / per_node, np.abs(a - b).max(axis=0) / per_node])


def settle_residuals(history: np.ndarray, window: int, lag: int, n_nodes: int) -> tuple:
    """The two steady-state measures of the end of ``history`` (time first, x and y per node).

    Returns
    -------
    (orbit, statistics)
        ``orbit``: ``max |q(t) - q(t - lag)|`` over the last ``window`` samples;
        ``statistics``: the largest change of the maximum, minimum and mean of
        each coordinate between that window and the one ``lag`` earlier. Both
        relative to each node's peak-to-peak in the last window (the larger of
        its ``x`` and ``y`` ranges): the largest of :func:`coordinate_residuals`.
    """
    per = coordinate_residuals(history, window, lag, n_nodes)
    return float(per[0].max()), float(per[1].max())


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


#: a residual above the tolerance still decays when a least-squares line through its logarithm
#: over the last four horizons falls by more than this (a tenth: the residual of a transient
#: slower than that over half the run or more cannot reach the tolerance before the cap) and by
#: more than DRIFT_RATIO times the scatter about it
MIN_DECAY = 0.1

#: the fewest tests a trend line (:func:`decaying`, :func:`observed_decay`, :func:`drifting`) is
#: fitted through
MIN_TREND_POINTS = 4


def _log_trend(times, residuals, tol: float):
    """The least-squares line through the logarithms of the residuals above ``tol``: ``(slope per
    step, fall over the span, RMS scatter about the line)``, or None for fewer than four."""
    t = np.asarray(times, float)
    y = np.asarray(residuals, float)
    keep = np.isfinite(y) & (y > tol)
    t, y = t[keep], np.log(y[keep])
    if len(t) < MIN_TREND_POINTS or t[-1] <= t[0]:
        return None
    x = t - t.mean()
    slope = float(x @ (y - y.mean()) / (x @ x))
    scatter = float(np.sqrt(np.mean((y - y.mean() - slope * x) ** 2)))
    return slope, -slope * (t[-1] - t[0]), scatter


def decaying(times, residuals, tol: float) -> bool:
    """Whether residuals above ``tol`` (one per test, at ``times``) still fall as a transient
    does: the least-squares line through their logarithms falls over the span by more than
    ``MIN_DECAY`` and ``DRIFT_RATIO`` times the RMS scatter about it. A slow transient whose
    residual falls steadily (a lightly damped whirl dying out) is not irregular motion, whose
    residual scatters about a level; residuals at or below the tolerance decide nothing here."""
    trend = _log_trend(times, residuals, tol)
    return trend is not None and trend[1] > MIN_DECAY and trend[1] > DRIFT_RATIO * trend[2]


def observed_decay(times, residuals, tol: float) -> float:
    """The decay time (in the unit of ``times``) of residuals that fall as a transient does
    (:func:`decaying`): ``-1 / slope`` of the line through their logarithms; inf where they do not.
    The residual over a lag that grows with the run falls more slowly than the transient it
    measures, so this is at least the transient's own decay time."""
    trend = _log_trend(times, residuals, tol)
    if trend is None or not (trend[1] > MIN_DECAY and trend[1] > DRIFT_RATIO * trend[2]):
        return math.inf
    return -1.0 / trend[0]


def drifting(times, statistics, tol: float) -> bool:
    """Whether the window statistics (rows: one test each; columns: each coordinate's maximum,
    minimum and mean over its window, relative to the peak-to-peak) drift over ``times``.

    A line is fitted to each column by least squares; a column drifts if the line's change over
    the span exceeds ``DRIFT_RATIO`` times the RMS scatter about it and ``tol``. Fewer than four
    tests cannot tell a level from a drift: then it says drifting.
    """
    t = np.asarray(times, float)
    y = np.asarray(statistics, float)
    if len(t) < MIN_TREND_POINTS or t[-1] <= t[0]:
        return True
    x = t - t.mean()
    slope = (x @ (y - y.mean(axis=0))) / (x @ x)
    fit = y.mean(axis=0) + np.outer(x, slope)
    scatter = np.sqrt(np.mean((y - fit) ** 2, axis=0))
    change = np.abs(slope) * (t[-1] - t[0])
    return bool(np.any((change > DRIFT_RATIO * scatter) & (change > tol)))


def _stalled(value: float, earlier: list) -> bool:
    """``value`` neither falls below ``DECAY_RATIO`` x the smallest of ``earlier`` nor rises
    above their largest / ``DECAY_RATIO``."""
    return bool(earlier) and DECAY_RATIO * min(earlier) < value < max(earlier) / DECAY_RATIO


def lag_share(lag: int, decay: float) -> float:
    """How much of a transient decaying with time constant ``decay`` (steps) a residual over
    ``lag`` steps sees, against what a lag of one decay time sees: ``(1 - exp(-lag / decay)) /
    (1 - 1/e)``, at most 1. A test's residuals are divided by it, so that a lag shorter than the
    decay time needs a residual smaller in proportion: what is left of the transient stays below
    1.6 tolerances either way (a residual ``r`` over ``lag`` leaves at most ``r / (1 - exp(-lag /
    decay))``)."""
    if not decay > 0 or lag >= decay:
        return 1.0
    return min(1.0, math.expm1(-lag / decay) / math.expm1(-1.0))


def _verdict(tests: list, done: int, orbit: float, stats: float, level, plan: _Plan, tol: float,
             previous_passed: bool | None = None):
    """The verdict of a test after ``done`` steps, given the tests before it (``(steps done,
    orbit residual, statistics residual, window levels)``), or None to go on: *settled* when
    both residuals pass here and at the test before (``previous_passed``, default: the last of
    ``tests``); *steady_irregular* when they do not pass
    but have stopped changing against the tests two to four horizons back, do not fall as a
    transient does (:func:`decaying`) and the window levels do not drift over the last four. The horizon is the decay time, or an eighth of the run if
    that is longer (a decay time underestimated, as the centred linearisation does near a fold,
    must not shorten it)."""
    passed = orbit <= tol and stats <= tol
    if passed:
        if previous_passed is None:
            previous_passed = bool(tests) and tests[-1][1] <= tol and tests[-1][2] <= tol
        return "settled" if previous_passed else None
    horizon = plan.horizon(done)
    span = [(d, o, st, lv) for d, o, st, lv in tests if done - 4 * horizon <= d]
    earlier = [(o, st) for d, o, st, _ in span if d <= done - 2 * horizon]
    times = [d for d, *_ in span] + [done]
    if (earlier and (orbit <= tol or _stalled(orbit, [o for o, _ in earlier]))
            and (stats <= tol or _stalled(stats, [st for _, st in earlier]))
            and not decaying(times, [o for _, o, _, _ in span] + [orbit], tol)
            and not decaying(times, [st for _, _, st, _ in span] + [stats], tol)
            and not drifting(times, [lv for *_, lv in span] + [level], tol)):
        return "steady_irregular"
    return None


class SteadyStateTests:
    """The steady-state tests of one run and their verdict, one :meth:`judge` per test of the
    plan's schedule (:meth:`_Plan.test_points`): which lag each test compares over, how its
    residuals count and what verdict they give. The residuals themselves come from the caller
    (:func:`~.operating_point.run_operating_point` measures the recorded nodes;
    :meth:`_Plan.least_steps` gives zeros for the settled floor), so that the run and its least
    steps follow one set of rules; the steady_irregular floor (:meth:`_Plan._least_irregular`)
    counts with the same pieces of the plan (:meth:`_Plan.is_verdict_test`,
    :meth:`_Plan.least_lag`, :meth:`_Plan.horizon`)."""

    def __init__(self, plan: _Plan, tol: float):
        self.plan, self.tol = plan, tol
        self.tests = []  # (steps done, orbit residual, statistics residual, window levels) of every verdict test
        self.early = []  # (steps done, largest residual) of the tests before the lag the rules need is recorded
        self.previous_passed = False

    @property
    def tested(self) -> bool:
        return bool(self.tests or self.early)

    def judge(self, done: int, recorded: int, measure) -> tuple:
        """The test after ``done`` steps at the speed, ``recorded`` of them recorded:
        ``(verdict or None, orbit residual, statistics residual, lag)``, ``measure(lag)`` giving
        the orbit and statistics residuals over ``lag`` steps and the last window's levels
        (:func:`settle_measures`). The lag is the one the rules need (:meth:`_Plan.lag_at`,
        with the run's own decay where faster than the linearised engine's,
        :func:`observed_decay`) once it is recorded; before, the least lag grown with the run
        (an early test: settled, or nothing). Residuals over a lag shorter than the decay time
        count in proportion (:func:`lag_share`)."""
        plan, tol = self.plan, self.tol
        recent = [(d, r) for d, r in self.early + [(d, max(o, st)) for d, o, st, _ in self.tests] if d >= done // 2]
        tau = observed_decay([d for d, _ in recent], [r for _, r in recent], tol)
        needed = plan.lag_at(done, tau)
        verdict_test = plan.is_verdict_test(recorded, needed, bool(np.isfinite(tau)))
        lag = plan.lag_unit * (min(needed if verdict_test else plan.least_lag(done),
                                   recorded - plan.window) // plan.lag_unit)
        lag = max(plan.min_lag, lag)
        orbit, stats, level = measure(lag)
        share = lag_share(lag, min(plan.decay, tau))
        orbit_n, stats_n = orbit / share, stats / share
        found = None
        tested = done - plan.record >= plan.min_transient
        if verdict_test:
            if tested:
                found = _verdict(self.tests, done, orbit_n, stats_n, level, plan, tol, self.previous_passed)
            self.tests.append((done, orbit_n, stats_n, level))
        else:
            self.early.append((done, max(orbit, stats)))
            if orbit_n <= tol and stats_n <= tol and self.previous_passed and tested:
                found = "settled"
        self.previous_passed = orbit_n <= tol and stats_n <= tol
        return found, orbit, stats, lag
