"""Steady states: continuous forcing phases, the forcing period, and transients that end when settled."""
from fractions import Fraction
from pathlib import Path

import numpy as np

from rotorstudy.analysis.regimes import VERDICTS
import pytest

from rotorstudy.engine.kinematics import common_period, rational_order
from rotorstudy.solver import build_system, case_from_dict, restart_state, run_operating_point, start_state
from rotorstudy.solver.linearised import decay_time, linearised_links, unbalance_response
from rotorstudy.study.sweep import classifier_section, regime_indicators, REGIME_DEFAULTS, section_samples, sweep_chunk
from rotorstudy.comparison import regime_class
from rotorstudy.analysis.regimes import REGIMES

from conftest import ENGINE

DATA = Path(__file__).parent / "data"
GROUP1 = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [1e8, 2.5e7, 2.5e7, 2.5e7, 1e8, 2.5e7])}
FIG10A = dict(engine=str(ENGINE), speed_ratio=1.5, bearing_clearance=1e-6,
              supports=dict(variant="nonlinear", sfds=["sfd2", "sfd3", "sfd4", "sfd6"], springs=GROUP1),
              unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14])


def test_common_period_of_rational_orders():
    # speed ratio 1.5: unbalances 1 and 2/3, ball passes 7.2 = 36/5 (rotor1) and 6.75 * 2/3 = 9/2 (rotor2)
    assert common_period([1.0, 2.0 / 3.0, 7.2, 4.5]) == 30
    assert common_period([1.0, 1.0, 7.2, 6.75]) == 20  # speed ratio 1
    assert common_period([1.0, 2.0 / 3.0, 20.0]) == 3  # linear supports with a 20-blade rub
    assert common_period([2.0, 4.0]) == Fraction(1, 2)
    assert common_period([1.0, np.sqrt(2.0)]) is None  # incommensurate: the forcing has no period
    assert common_period([]) is None
    assert rational_order(0.4) == Fraction(2, 5)


@pytest.mark.parametrize("ratio, variant, rub, expected, section", [
    (1.5, "nonlinear", False, 30, ("common", 10)), (1.0, "nonlinear", False, 20, ("common", 20)),
    (1.5, "linear", True, 3, ("common", 1)), (1.5, "nonlinear", True, 30, ("common", 10)),
    (1.37, "nonlinear", False, 685, (None, 0))])
def test_forcing_period_of_the_paper_engine(ratio, variant, rub, expected, section):
    """Unbalances, ball passes (eq 30) and blade passing set the forcing period; one too long for a
    record (speed ratio 1.37 = 137/100: 685 revolutions) is treated as none, and no period is claimed."""
    sfds = [] if variant == "linear" else ["sfd2", "sfd3", "sfd4", "sfd6"]
    case = case_from_dict(dict(FIG10A, speed_ratio=ratio, rub=dict(enabled=rub),
                               supports=dict(variant=variant, sfds=sfds, springs=GROUP1)))
    s = build_system(case, 10800.0)
    assert s.forcing_period() == expected
    assert classifier_section(s) == section


def test_forcing_phases_continue_across_a_speed_step():
    """A sweep's next speed starts with every spool, cage and blade where the last one left it:
    the unbalance direction and the link forces are the same just before and just after the step."""
    case = case_from_dict(dict(FIG10A, rub=dict(enabled=True)))
    s1 = build_system(case, 12000.0)
    st = start_state(s1)
    rec, st = run_operating_point(s1, st, max_transient_revolutions=0)
    s2 = build_system(case, 12150.0, engine=s1.engine, like=s1)
    new = restart_state(s2, st)
    g1, *_ = s1.link_state(st.q, st.v, st.angles)
    g2, *_ = s2.link_state(new.q, new.v, new.angles)
    np.testing.assert_allclose(g2, g1, rtol=0, atol=1e-12 * np.abs(g1).max())
    f1 = s1.external_force(st.angles) - s1.assembly.f_gravity
    f2 = s2.external_force(new.angles) - s2.assembly.f_gravity
    i, j = s1.exc_dofs[0]
    # same direction, magnitude scaled by the square of the speed
    np.testing.assert_allclose(f2[[i, j]], f1[[i, j]] * (12150.0 / 12000.0) ** 2, rtol=0,
                               atol=1e-12 * np.abs(f1[[i, j]]).max())
    # phases taken from the absolute time (the old sweeps) would have jumped here
    jump = np.angle(np.exp(1j * (s2.omegas * st.t - st.angles)))
    assert np.max(np.abs(jump)) > 0.1


def test_decay_time_is_that_of_the_least_damped_mode(tmp_path):
    """On a linear rotor (no nonlinear links) the decay time is 1 / min(zeta omega_n) of its modes."""
    from rotorstudy.engine import modal_analysis

    case = case_from_dict(dict(engine=str(DATA / "single_rotor.yaml"), supports=dict(variant="linear"),
                               unbalance=[dict(node=3, value=1e-5)], record_nodes=[3]))
    s = build_system(case, 6000.0)
    m = modal_analysis(s.assembly, s.speeds, damped=True)
    sigma = np.min(m.damping_ratio * 2 * np.pi * m.frequency_hz)
    assert decay_time(s) == pytest.approx(1.0 / sigma, rel=1e-6)


def test_settled_response_of_a_linear_rotor_is_its_harmonic_response():
    """From rest, the run ends its transient by itself and records the closed-form steady response:
    the peak-to-peak of the unbalance response of the linear rotor, to the settle tolerance."""
    case = case_from_dict(dict(engine=str(DATA / "single_rotor.yaml"), supports=dict(variant="linear"),
                               unbalance=[dict(node=3, value=1e-5)], record_nodes=[3],
                               integration=dict(steps_per_revolution=512, max_transient_revolutions=3000)))
    s = build_system(case, 9000.0)
    rec, _ = run_operating_point(s)
    assert rec.settling.settled
    # the transient it needed is several decay times: starting from rest, the homogeneous part decays
    tau_revs = rec.settling.decay_time * 9000.0 / 60.0
    assert rec.settling.transient_revolutions > 2 * tau_revs
    expected = unbalance_response(s, [9000.0], [3], linearised_links(s))[0, 0]
    measured = np.ptp(rec.q[:, 1])
    assert measured == pytest.approx(expected, rel=0.01)


def _class(ind):
    return regime_class(REGIMES[ind["regime_code"]])


@pytest.mark.parametrize("rpm", [9000.0, 20100.0, 33900.0])
def test_sweep_point_is_the_steady_state_of_a_long_run(rpm):
    """A speed reached by continuation in a sweep records the same steady state as a run from the
    static equilibrium many times longer: same regime class, Poincare spread within
    max(0.005, 20 %), peak-to-peak within 1 % (nodes 5 and 14, Fig 10a configuration). The speed
    has a verdict before the cap: settled, or periodic at the recorded nodes but irregular in the
    full state where the outer rings rattle inside the 1 um clearance and the orbit repeats only
    to 0.1-0.6 % of its peak-to-peak, about the settle tolerance (which of the two depends on
    rounding: the rattling is irregular)."""
    ds = sweep_chunk(FIG10A, [rpm - 300.0, rpm - 150.0, rpm], 1200.0, "test")
    assert VERDICTS[int(ds["verdict"].values[-1])] in ("settled", "periodic_at_nodes")
    long_case = case_from_dict(dict(FIG10A, integration=dict(min_transient_revolutions=1500,
                                                            max_transient_revolutions=1500)))
    s = build_system(long_case, rpm)
    rec, _ = run_operating_point(s)
    label, stride = classifier_section(s)
    sec = section_samples(s, rec, ds.sizes[f"sample_{label}"])[label].reshape(-1, 2, 2)
    q = rec.q.reshape(len(rec.t), 2, 2)
    f0 = s.reference_omega / (2 * np.pi) / float(s.forcing_period())
    for j in range(2):
        ref = regime_indicators(rec.t, q[:, j], sec[:, j], stride, f0, s.steps_per_revolution, REGIME_DEFAULTS, 2)
        code = int(ds["regime_code"].values[-1, j])
        assert regime_class(REGIMES[code]) == _class(ref)
        spread = float(ds["poincare_spread"].values[-1, j])
        assert abs(spread - ref["poincare_spread"]) <= max(0.005, 0.2 * ref["poincare_spread"])
        np.testing.assert_allclose(ds["peak_to_peak"].values[-1, j], np.ptp(q[:, j], axis=0), rtol=0.01)


def test_vc_orders_are_carried_by_the_operating_point_dataset():
    """Eq 30's varying-compliance orders of the paper's bearings (7.2 on rotor1, 6.75 on rotor2)
    come with the dataset, so the VC figures read them there instead of re-reading the engine."""
    import json

    from rotorstudy.io import operating_point_dataset

    s = build_system(case_from_dict(dict(FIG10A, integration=dict(record_revolutions=4))), 10800.0)
    assert s.vc_orders() == {"rotor1": [7.2], "rotor2": [6.75]}
    rec, _ = run_operating_point(s, max_transient_revolutions=0)
    assert json.loads(operating_point_dataset(s, rec).attrs["vc_orders"]) == {"rotor1": [7.2], "rotor2": [6.75]}


def test_drift_is_told_from_scatter():
    """The stationarity test of the steady-state verdict: window statistics that scatter about a
    level do not drift; the same scatter on a slope of five times it does; too few tests to tell
    count as drifting (seeded)."""
    from rotorstudy.solver.steady_state import drifting

    rng = np.random.default_rng(7)
    t = np.arange(12.0)
    noise = rng.normal(size=(12, 6)) * 0.02
    assert not drifting(t, 0.5 + noise, tol=0.0025)
    slope = np.outer(t / t[-1], np.full(6, 5 * 0.02 * 3))
    assert drifting(t, 0.5 + noise + slope, tol=0.0025)
    assert not drifting(t, 0.5 + 1e-4 * t[:, None] * np.ones(6), tol=0.0025)  # a drift below the tolerance
    assert drifting(t[:3], 0.5 + noise[:3], tol=0.0025)


def test_a_residual_that_falls_as_a_transient_does_is_told_from_one_that_scatters():
    """The rule that keeps a slowly dying whirl from being called irregular: residuals on an
    exponential decay (a tenth over the span, with 1 % scatter) are decaying; the same scatter
    about a level, a level alone, and residuals at the tolerance are not (seeded)."""
    from rotorstudy.solver.steady_state import decaying

    rng = np.random.default_rng(11)
    t = np.arange(10.0)
    noise = np.exp(rng.normal(size=10) * 0.01)
    tol = 0.0025
    assert decaying(t, 0.01 * np.exp(-0.15 * t / t[-1]) * noise, tol)
    assert not decaying(t, 0.01 * np.exp(-0.05 * t / t[-1]) * noise, tol)  # under a tenth: irregular if it stays
    assert not decaying(t, 0.01 * np.exp(rng.normal(size=10) * 0.3), tol)  # scatter, no trend
    assert not decaying(t, np.full(10, 0.01), tol)
    assert not decaying(t, np.full(10, 0.5 * tol), tol)  # below the tolerance: decides nothing
    assert not decaying(t[:3], 0.01 * np.exp(-t[:3]), tol)  # too few to tell


def test_the_coordinates_that_kept_a_run_from_settling_are_named():
    """Two nodes, one repeating exactly, one with a 1 % irregular part in y: the per-coordinate
    residuals put it on node 14 y alone, their largest is the run's residual, and the words name it."""
    from rotorstudy.solver.operating_point import deciding_coordinates
    from rotorstudy.solver.steady_state import coordinate_residuals, settle_residuals

    rng = np.random.default_rng(2)
    t = np.arange(4000) * 2 * np.pi / 100
    h = np.column_stack([np.cos(t), np.sin(t), np.cos(t), np.sin(t) + 0.01 * rng.normal(size=t.size)])
    per = coordinate_residuals(h, 1000, 2000, 2)
    assert per.shape == (2, 4) and per[:, :3].max() < 1e-12 and per[0, 3] > 0.01
    assert (per[0].max(), per[1].max()) == settle_residuals(h, 1000, 2000, 2)
    words = deciding_coordinates(per, [(5, "x"), (5, "y"), (14, "x"), (14, "y")], 0.0025)
    assert words.startswith("orbit residual above the tolerance at node 14 y") and "node 5" not in words


def test_a_sweep_calls_an_irregular_state_with_periodic_nodes_periodic_at_nodes():
    from rotorstudy.analysis.regimes import VERDICT_WORDS, VERDICTS, refined_verdict

    assert refined_verdict("steady_irregular", ["period-1", "period-2"]) == "periodic_at_nodes"
    assert refined_verdict("chaotic_state", ["period-1"]) == "periodic_at_nodes"
    assert refined_verdict("steady_irregular", ["period-1", "chaotic"]) == "steady_irregular"
    assert refined_verdict("unsettled", ["period-1"]) == "unsettled"
    assert refined_verdict("settled", ["period-1"]) == "settled"
    assert VERDICTS.index("settled") == 0 and VERDICTS.index("chaotic_state") == 3  # codes of old datasets kept
    assert set(VERDICT_WORDS) == set(VERDICTS)


@pytest.mark.parametrize("window, lag, nodes", [(7680, 15360, 2), (600, 1800, 3), (3, 2, 1)])
def test_the_compiled_settle_measures_are_their_numpy_twins_to_the_bit(window, lag, nodes):
    """The steady-state test's kernel (one pass) gives its readable twins' residuals and window
    levels exactly, on decaying two-frequency orbits with noise (seeded); a non-finite sample
    gives NaN."""
    from rotorstudy.solver.steady_state import _window_levels, settle_measures, settle_residuals

    rng = np.random.default_rng(11)
    t = np.arange(lag + window) * 1e-4
    cols = [(1 + k) * 1e-5 * np.exp(-3 * t) * np.sin(300 * t + k) + 2e-6 * np.cos(77 * t) + 1e-8 * rng.normal(size=t.size)
            for k in range(2 * nodes)]
    h = np.stack(cols, axis=1)
    level = np.empty(3 * h.shape[1])
    orbit, stats = settle_measures(h, window, lag, nodes, level)
    assert (orbit, stats) == settle_residuals(h, window, lag, nodes)
    assert np.array_equal(level, _window_levels(h[-window:], nodes))
    h[-1, 0] = np.nan
    assert all(np.isnan(v) for v in settle_measures(h, window, lag, nodes, level)) and np.isnan(level).all()


def test_history_buffer_keeps_the_last_samples():
    """The run's sample buffer, appended in slices of any size, holds what concatenating them
    and keeping the tail would (seeded)."""
    from rotorstudy.solver.operating_point import _History

    rng = np.random.default_rng(3)
    h = _History(keep=50, width=2)
    q_all, v_all, e_all = np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)
    for m in [60, 7, 13, 49, 1, 30, 50, 3, 3, 22] * 3:
        q, v, e = rng.normal(size=(m, 2)), rng.normal(size=(m, 2)), rng.normal(size=m)
        h.append(q, v, e)
        q_all, v_all, e_all = np.concatenate([q_all, q]), np.concatenate([v_all, v]), np.concatenate([e_all, e])
        for k in (1, 17, 50):
            hq, hv, he = h.last(k)
            assert np.array_equal(hq, q_all[-k:]) and np.array_equal(hv, v_all[-k:]) and np.array_equal(he, e_all[-k:])


def test_a_rotor_floating_in_its_clearance_settles_on_its_orbit():
    """The test rig without gravity: at the static equilibrium the shaft floats inside its
    2 um bearing clearance, so the linearised engine has an undamped mode (decay time inf). Its
    steady state is a clean period-1 orbit at 9000 rpm; the lag then comes from the run alone
    (before: the lag was the whole cap, and 3010 revolutions ended NOT settled)."""
    from rotorstudy.analysis.regimes import REGIMES

    doc = dict(engine=str(DATA / "single_rotor.yaml"), unbalance=[dict(node=3, value=1e-5)], record_nodes=[3],
               integration=dict(steps_per_revolution=256, max_transient_revolutions=3000))
    ds = sweep_chunk(doc, [9000.0], 3000.0, "rig")
    assert np.isinf(ds["decay_time"].values[0])
    assert ds["settled"].values[0] == 1 and ds["transient_revolutions"].values[0] < 1000
    assert REGIMES[int(ds["regime_code"].values[0, 0])] == "period-1"


def _study_case(study, **integration):
    from rotorstudy.study.config import all_studies, case_dict
    from rotorstudy.yamlio import load_yaml

    root = Path(__file__).resolve().parents[1]
    cfg = load_yaml((root / "config" / "config.yaml").read_bytes())
    doc = case_dict(cfg, all_studies(cfg)[study], root)
    doc.setdefault("integration", {}).update(integration)
    return case_from_dict(doc, study)


@pytest.mark.parametrize("study", ["nlrub_r15_c1um", "linrub_kc_high"])
def test_a_runs_decay_times_from_one_linearisation_are_each_speeds_own(study):
    """A run linearises its links at the static equilibrium once (their tangent there does not
    depend on the speed; linear bearings' coefficients do, and are linearised at every speed):
    the decay time of each speed is the one of its own linearisation, to the bit."""
    from rotorstudy.study.sweep import DecayTimes

    case = _study_case(study)
    decay = DecayTimes()
    system = None
    for rpm in (9000.0, 21000.0, 33000.0):
        system = build_system(case, rpm, like=system)
        assert decay(system) == decay_time(system)


@pytest.mark.parametrize("rpm", [7800.0, 12750.0, 15450.0])
def test_a_speed_ended_early_as_irregular_is_irregular_at_the_cap(rpm):
    """The 10 um clearance study (norub_g1_c10um, Fig 10c): from the static equilibrium the
    steady-state test ends these speeds as steady_irregular (residuals above the tolerance that
    have stopped changing, statistics that do not drift) before the 400-revolution cap;
    integrated on to the cap, the motion is still not periodic there: its orbit residual stays
    above the tolerance, and the classifier does not call it periodic."""
    case = _study_case("norub_g1_c10um")
    system = build_system(case, rpm)
    cap = float(case.integration.max_transient_revolutions)
    rec, state = run_operating_point(system)
    st = rec.settling
    # here (AMD EPYC) they end after 100, 110 and 130 revolutions; another CPU's rounding may move that
    assert st.verdict == "steady_irregular" and st.transient_revolutions < cap, (st.verdict, st.transient_revolutions)
    assert 0 < st.least_steps <= rec.work["steps"]
    rest = cap - st.transient_revolutions
    on = build_system(_study_case("norub_g1_c10um", min_transient_revolutions=rest, max_transient_revolutions=rest + 1),
                      rpm, like=system)
    rec_cap, _ = run_operating_point(on, state)
    assert rec_cap.settling.verdict != "settled"
    assert rec_cap.settling.residual > float(case.integration.settle_tolerance)
    label, stride = classifier_section(on)
    n_sec = int(len(rec_cap.t) // on.steps_per_revolution)
    sec = section_samples(on, rec_cap, n_sec)[label].reshape(-1, 2, 2)
    q = rec_cap.q.reshape(len(rec_cap.t), 2, 2)
    f0 = on.reference_omega / (2 * np.pi) / float(on.forcing_period())
    for j in range(2):
        ind = regime_indicators(rec_cap.t, q[:, j], sec[:, j], stride, f0, on.steps_per_revolution, REGIME_DEFAULTS, 2)
        assert not _class(ind).startswith("period"), (j, REGIMES[ind["regime_code"]])


# speeds whose exponent exceeds 3 standard errors by a wide margin, at the test and at the cap
# (here 8.0 / 5.9, 8.3 / 6.9 and 7.2 / 5.6 errors): a chaotic run's estimate moves with the CPU's
# rounding by about one error, and neighbouring speeds at 3.3-4 errors would not hold on another CPU
@pytest.mark.parametrize("study, rpm", [("nlrub_r10_c10um", 33000.0), ("nlrub_r15_c10um", 33450.0),
                                        ("norub_g1_c10um", 41100.0)])
def test_a_speed_ended_early_as_chaotic_is_irregular_at_the_cap(study, rpm):
    """Three speeds of the 10 um studies that ran to the 400-revolution cap unsettled (their
    decay times, 150-215 revolutions, leave the stationarity test no verdict before it): the
    chaos test ends them after the test and a record (124-154 revolutions) as chaotic_state, the
    state's largest Lyapunov exponent positive beyond 3 standard errors. Integrated on to the
    cap, the motion is still irregular there: not settled, the nodes' orbit residual above the
    tolerance, and the exponent measured again at the cap still positive beyond 3 errors."""
    from rotorstudy.solver.lyapunov import largest_lyapunov_exponent

    case = _study_case(study)
    system = build_system(case, rpm)
    cap = float(case.integration.max_transient_revolutions)
    rec, state = run_operating_point(system)
    st = rec.settling
    assert st.verdict == "chaotic_state", st.describe()
    assert st.transient_revolutions < cap / 2 and st.lyapunov_exponent > 3 * st.lyapunov_standard_error
    assert rec.work["steps"] == len(rec.t) + round(st.transient_revolutions * system.steps_per_revolution)
    assert rec.work["steps"] == st.least_steps  # the chaos test's verdict comes at its planned end
    # what decided it, over one lag unit of the chaos test's record: a node's orbit residual above the tolerance
    assert st.coordinate_residuals.shape == (2, 4) and st.deciding.startswith("orbit residual above the tolerance")
    rest = cap - st.transient_revolutions
    on = build_system(_study_case(study, min_transient_revolutions=rest, max_transient_revolutions=rest + 1,
                                  chaos_test_revolutions=0), rpm, like=system)
    rec_cap, state_cap = run_operating_point(on, state)
    assert rec_cap.settling.verdict != "settled"
    assert rec_cap.settling.residual > float(case.integration.settle_tolerance)
    again = largest_lyapunov_exponent(on, state_cap, 32, renormalise_steps=on.steps_per_revolution)
    assert again.positive(3.0), (again.exponent, again.standard_error)


def test_the_chaos_test_runs_only_where_the_stationarity_test_has_no_time_and_a_transient_does_not_pass_it():
    """Linear supports with rub (linrub_kc_low, 20100 rpm, a stable periodic orbit): with its own
    decay time (29 revolutions) the speed is not tested and its record is bitwise that of a run
    without the test; told that its transient decays in 5 s (3350 revolutions: the stationarity
    test has no time before the cap), the chaos test runs, and the transient from the static
    equilibrium, however slow it is said to be, gives a negative exponent: the speed is not
    ended as chaotic, the run goes on (here to the cap, the lag being the 5 s it was told)."""
    from rotorstudy.solver.steady_state import settling_plan

    system = build_system(_study_case("linrub_kc_low"), 20100.0)
    assert settling_plan(system).chaos_start == -1
    rec, _ = run_operating_point(system)
    off = build_system(_study_case("linrub_kc_low", chaos_test_revolutions=0), 20100.0)
    rec_off, _ = run_operating_point(off)
    assert rec.settling.verdict == rec_off.settling.verdict == "settled"
    assert np.array_equal(rec.q, rec_off.q) and np.isnan(rec.settling.lyapunov_exponent)
    assert settling_plan(system, decay_time=5.0).chaos_start >= 0
    slow, _ = run_operating_point(system, decay_time=5.0)
    assert slow.settling.verdict != "chaotic_state"
    # about -22 +- 9 1/s here; the least-damped linearised mode decays at -1/(29 revolutions) = -11.5 1/s
    assert slow.settling.lyapunov_exponent < 0.0


def test_a_motion_steady_from_its_first_step_ends_at_the_tests_least_steps():
    """The fewest steps the steady-state test's rules allow for a verdict
    (``_Plan.least_steps``, recorded per speed as ``least_steps``) are what a run takes when its
    motion is steady from the first step: linear supports with rub (linrub_kc_low, 20100 rpm,
    a stable periodic orbit) run on from their settled state settle at exactly that many steps
    (the record and the lag filled, two tests passed), while the run that reached that state
    from the static equilibrium took more (its transient); with a cap of one revolution the run
    from the static equilibrium ends unsettled at the cap's least steps."""
    from rotorstudy.solver.steady_state import settling_plan

    system = build_system(_study_case("linrub_kc_low"), 20100.0)
    plan = settling_plan(system)
    first, state = run_operating_point(system)
    assert first.settling.verdict == "settled"
    assert first.work["steps"] > first.settling.least_steps == plan.least_steps("settled") > plan.record
    tested = []  # the transient (revolutions) at each test the run makes
    on, _ = run_operating_point(system, state.copy(),
                                progress=lambda tr, cap, orbit, stats: np.isfinite(orbit) and tested.append(tr))
    assert on.settling.verdict == "settled"
    assert on.work["steps"] == on.settling.least_steps == plan.least_steps("settled")
    # the plan's schedule is the run's: every test at its point, the last where the run ended
    points = [done for done, _ in plan.test_points() if done <= on.work["steps"]]
    assert np.allclose(tested, [(d - plan.record) / system.steps_per_revolution for d in points])
    assert points[-1] == on.work["steps"]
    # a decay time that puts the planned lag's first test after the record (0.2 s: a lag of 18432
    # steps against a record of 12288) leaves the steady motion to the early tests, over the least
    # lag with its residuals scaled by the lag's share of the decay: it settles there, and its least
    # steps say so (they counted from the planned first test, 22528 steps, 9216 too many)
    slow = settling_plan(system, decay_time=0.2)
    early, _ = run_operating_point(system, state.copy(), decay_time=0.2)
    assert early.settling.verdict == "settled"
    assert early.work["steps"] == early.settling.least_steps == slow.least_steps("settled") < slow.first
    capped, _ = run_operating_point(system, max_transient_revolutions=1.0)
    assert capped.settling.verdict == "unsettled"
    assert capped.work["steps"] == capped.settling.least_steps
    # the rules order the verdicts: an irregular motion needs more than a settled one, the cap most
    assert plan.least_steps("settled") < plan.least_steps("steady_irregular") < plan.least_steps("unsettled")
    assert plan.least_steps("chaotic_state") == -1  # no chaos test at this speed
    with pytest.raises(ValueError, match="diverged"):
        plan.least_steps("diverged")


def _first_verdict(plan, residuals, levels):
    """The run's own rules (``SteadyStateTests`` on the plan's schedule) given the residual and the
    window levels of each test: ``(verdict, steps done)``, or ``(None, cap)``."""
    from rotorstudy.solver.steady_state import SteadyStateTests

    tests = SteadyStateTests(plan, 0.0025)
    done = -1
    for k, (done, recorded) in enumerate(plan.test_points()):
        r = residuals(k, done)
        found = tests.judge(done, recorded, lambda lag: (r, r, levels(k)))[0]
        if found is not None:
            return found, done
    return None, done


@pytest.mark.parametrize("decay", [0.05, 0.25, 0.4])
def test_no_residuals_give_a_verdict_before_its_least_steps(decay):
    """``least_steps`` is a floor for every verdict, whatever the residuals: a seeded family of
    residual sequences (decaying from 2 to 1e3 tolerances with time constants of 2-60 test
    intervals, then stalled or scattered at 0.3-8 tolerances, or growing), fed to the run's own
    rules on the plans of a speed with a short decay time and two whose planned lag is longer than
    the record (no chaos test at any), gives no settled or steady_irregular verdict before it, and reaches it (the
    irregular floor is a bound of the rules, and tight on these plans). The sequences that decay
    first start the verdict tests before the planned lag is recorded, and some of them end
    irregular sooner than two horizons after the planned lag's first test, where the count the
    study recorded before counted from (it exceeded the steps taken at 81 speeds)."""
    from rotorstudy.solver.steady_state import settling_plan

    plan = settling_plan(build_system(_study_case("linrub_kc_low"), 20100.0), decay_time=decay)
    tol = 0.0025
    rng = np.random.default_rng(7)
    least = {v: plan.least_steps(v) for v in ("settled", "steady_irregular")}
    ends = {"settled": [], "steady_irregular": []}
    for _ in range(300):
        start, tau = tol * 10 ** rng.uniform(0.3, 3.0), rng.uniform(2.0, 60.0)
        level, scatter, grow = tol * 10 ** rng.uniform(-0.5, 0.9), rng.uniform(0.0, 0.3), rng.random() < 0.1
        noise = rng.standard_normal(400)
        wobble = rng.standard_normal((400, 6)) * rng.uniform(0.0, 0.02)

        def residuals(k, done):
            r = max(start * np.exp(-k / tau), level) * (1.0 + scatter * noise[k % 400])
            return r * (1.0 + 0.05 * k) if grow else r

        found, done = _first_verdict(plan, residuals, lambda k: wobble[k % 400])
        if found in ends:
            ends[found].append(done)
    for verdict, done in ends.items():
        assert done, verdict  # the family reaches both verdicts
        assert min(done) >= least[verdict] > 0, (verdict, min(done), least[verdict])
    # both floors are reached: by residuals of zero from the first test, and by one of the family
    assert _first_verdict(plan, lambda k, d: 0.0, lambda k: np.zeros(6)) == ("settled", least["settled"])
    assert min(ends["steady_irregular"]) == least["steady_irregular"]
    if plan.first > plan.record:  # the verdict tests can start before the planned lag is recorded
        # and end a run irregular sooner than two horizons after the planned lag's first test
        assert min(ends["steady_irregular"]) < plan.min_transient + plan.first + 2 * plan.decay


def test_every_speed_not_settled_with_periodic_nodes_is_explained():
    """The explanations table of a synthetic sweep: the periodic_at_nodes and the unsettled speed
    whose nodes are period-n are listed with the coordinate that decided them and every one above
    the study's tolerance; a settled, a diverged and an irregular speed with a chaotic node are not."""
    import json

    import xarray as xr

    from rotorstudy.comparison import verdict_explanation_rows

    codes = [VERDICTS.index(v) for v in ("settled", "periodic_at_nodes", "unsettled", "steady_irregular", "unsettled")]
    regimes = np.array([[0, 0], [0, 1], [0, 0], [0, REGIMES.index("chaotic")], [0, 0]])
    orbit = np.zeros((5, 2, 2))
    orbit[1, 1, 1], orbit[1, 0, 0] = 0.004, 0.003
    orbit[2, 0, 1] = 0.02
    ds = xr.Dataset({
        "verdict": (("branch", "rpm"), np.array([codes])),
        "regime_code": (("branch", "rpm", "node"), regimes[None]),
        "diverged": (("branch", "rpm"), np.array([[False, False, False, False, True]])),
        "coordinate_residual": (("branch", "rpm", "node", "direction"), orbit[None]),
        "coordinate_statistics_residual": (("branch", "rpm", "node", "direction"), 0.5 * orbit[None]),
        **{k: (("branch", "rpm"), np.full((1, 5), 1.0)) for k in (
            "settle_residual", "settle_statistics_residual", "lyapunov_exponent", "lyapunov_standard_error",
            "transient_revolutions")}},
        coords={"branch": ["up"], "rpm": [1.0, 2.0, 3.0, 4.0, 5.0], "node": [5, 14], "direction": ["x", "y"]},
        attrs={"integration": json.dumps({"settle_tolerance": 0.0025})})
    rows = verdict_explanation_rows({"s": ds})
    assert [(r["rpm"], r["verdict"]) for r in rows] == [(2.0, "periodic_at_nodes"), (3.0, "unsettled")]
    assert rows[0]["largest_coordinate"] == "node 14 y" and rows[0]["largest_coordinate_residual"] == 0.004
    assert rows[0]["coordinates_above_tolerance"] == "node 14 y 0.004; node 5 x 0.003"
    assert rows[1]["largest_coordinate"] == "node 5 y" and rows[0]["node_regimes"] == "node 5: period-1; node 14: period-2"


def test_a_linear_engine_is_settled_at_every_speed():
    """The paper's engine on its linear supports without a rub: a run-up over its whole speed
    range (every 3600 rpm) is settled at every speed, and each record is period-1 at both nodes:
    a linear engine's forced response repeats, and the test must say so (the verdict's other way)."""
    doc = dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(variant="linear"),
               unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14])
    ds = sweep_chunk(doc, np.arange(6300.0, 42301.0, 3600.0), 400.0, "linear/up")
    assert (ds["verdict"].values == VERDICTS.index("settled")).all(), ds["verdict"].values
    assert (ds["regime_code"].values == REGIMES.index("period-1")).all()


VC_RIG_SPEEDS = [float(r) for r in range(2000, 13001, 1000)]


def _vc_rig_sweep(max_transient=1000.0):
    doc = dict(engine=str(DATA / "vc_rig.yaml"), unbalance=[], record_nodes=[3, 11],
               integration=dict(max_transient_revolutions=max_transient))
    return sweep_chunk(doc, VC_RIG_SPEEDS, max_transient, "vc_rig")


def test_a_rig_forced_by_varying_compliance_alone_is_settled_and_period_one_at_every_speed():
    """Held out: a rotor on two ball bearings under gravity, forced by their varying compliance
    alone (forcing period 2/9 of a revolution), swept from 2000 to 13000 rpm: every speed settled
    and period-1 at the shaft's middle and at a ring, its steps per revolution a multiple of 9.
    The mechanism this guards: 400 or 1200 steps per revolution put 88.9 or 266.7 steps in a
    forcing period, so the test's lag (a whole number of periods, rounded to steps once per period)
    compared the orbit with itself at a drifting phase: at the default cap all 12 speeds ended
    unsettled or irregular, with orbit residuals of 0.07-1.0. The cap is 1000 revolutions: the rig's damping is
    mass-proportional at alpha = 1/s, so its slowest transient decays in about 2/alpha = 2 s
    (700 revolutions at 7000 rpm before it repeats to the tolerance), which the linearised decay
    time (0.35 s) does not see."""
    ds = _vc_rig_sweep()
    verdicts = [VERDICTS[int(v)] for v in ds["verdict"].values]
    assert verdicts == ["settled"] * len(VC_RIG_SPEEDS), list(zip(VC_RIG_SPEEDS, verdicts))
    assert np.all(ds["regime_code"].values == 0)
    assert np.all(ds["settle_residual"].values <= 0.0025)
    steps = np.rint(60.0 / np.asarray(VC_RIG_SPEEDS) / ds["time_step"].values).astype(int)
    assert np.all(steps % 9 == 0), steps


def test_a_step_out_of_phase_with_the_forcing_period_is_what_kept_the_vc_rig_unsettled(monkeypatch):
    """The same rig with the alignment of the step to the forcing period turned off: the orbit
    residual over the lag is of the order of the motion itself at 6000 rpm (not a transient: the
    aligned run settles there in 133 revolutions)."""
    from rotorstudy.solver import system as system_module

    monkeypatch.setattr(system_module, "MAX_ALIGNMENT_SHARE", -1.0)
    doc = dict(engine=str(DATA / "vc_rig.yaml"), unbalance=[], record_nodes=[3, 11],
               integration=dict(max_transient_revolutions=400.0))
    ds = sweep_chunk(doc, [6000.0], 400.0, "vc_rig")
    assert VERDICTS[int(ds["verdict"].values[0])] != "settled" and float(ds["settle_residual"].values[0]) > 0.5
    assert int(round(0.01 / float(ds["time_step"].values[0]))) % 9 != 0
