"""Periodic orbits by shooting and their Floquet multipliers (rotorstudy.orbits, and the engine
through rotorstudy.solver.engine_orbits):
a linear forced oscillator in closed form, the forced Duffing oscillator against harmonic
balance and Liouville's formula, and the engine against its own time integration."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from rotorstudy.orbits import (ContinuationOptions, OrbitProblem, ShootingOptions, continuation, floquet_multipliers,
                               periodic_orbit, stability)
from rotorstudy.solver.engine_orbits import engine_flow, engine_problem, engine_scale


def _linear_oscillator():
    """Two masses on springs with damping, the first forced by cos(w t): x' = A x + b cos(w t)."""
    m = np.diag([1.0, 0.5])
    k = np.array([[3.0, -1.0], [-1.0, 1.0]])
    c = 0.05 * k + 0.02 * m
    mi = np.linalg.inv(m)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-mi @ k, -mi @ c]])
    b = np.concatenate([np.zeros(2), mi @ np.array([1.0, 0.0])])
    return A, b


def test_linear_forced_oscillator_orbit_and_multipliers_in_closed_form():
    A, b = _linear_oscillator()
    w = 1.3
    T = 2 * np.pi / w
    P = np.linalg.solve(1j * w * np.eye(4) - A, b)  # x_p(t) = Re(P exp(i w t))
    E = expm(A * T)

    def flow(x):  # exact: homogeneous part decays by E, the particular part is periodic
        return E @ (x - P.real) + P.real

    orbit = periodic_orbit(flow, np.zeros(4), np.ones(4), ShootingOptions(tol=1e-12))
    assert orbit.converged and orbit.newton_iterations <= 2
    assert np.allclose(orbit.x, P.real, atol=1e-10)
    mu = floquet_multipliers(flow, orbit.x, np.ones(4), ShootingOptions(multipliers=4))
    expected = np.exp(np.linalg.eigvals(A) * T)
    assert np.allclose(np.sort(np.abs(mu)), np.sort(np.abs(expected)), rtol=1e-6)
    assert np.allclose(np.sort_complex(mu), np.sort_complex(expected), atol=1e-6)
    assert stability(mu) == "stable"


DELTA, ALPHA, BETA, GAMMA, OMEGA = 0.1, 1.0, 0.2, 0.3, 1.25


def _duffing_flow():
    T = 2 * np.pi / OMEGA

    def rhs(t, y):
        return [y[1], GAMMA * np.cos(OMEGA * t) - DELTA * y[1] - ALPHA * y[0] - BETA * y[0] ** 3]

    def flow(x):
        return solve_ivp(rhs, (0.0, T), x, method="DOP853", rtol=1e-11, atol=1e-12).y[:, -1]

    def first_harmonic(x):
        t = np.linspace(0.0, T, 257)[:-1]
        y = solve_ivp(rhs, (0.0, T), x, method="DOP853", rtol=1e-11, atol=1e-12, t_eval=t).y[0]
        return 2 * abs(np.mean(y * np.exp(-1j * OMEGA * t)))

    return flow, first_harmonic, T


def _harmonic_balance_amplitudes():
    """One-harmonic balance: A^2 [(alpha - w^2 + 3/4 beta A^2)^2 + (delta w)^2] = gamma^2."""
    k, c = ALPHA - OMEGA ** 2, 0.75 * BETA
    r = np.roots([c * c, 2 * k * c, k * k + (DELTA * OMEGA) ** 2, -GAMMA ** 2])
    r = np.sort(r[np.abs(r.imag) < 1e-12].real)
    return np.sqrt(r[r > 0])


def test_duffing_three_orbits_match_harmonic_balance_and_liouville():
    """Inside the fold pair of the hardening Duffing oscillator three periodic orbits coexist:
    shooting from the harmonic-balance guesses finds each; their first-harmonic amplitudes are the
    balance's within 3 % (the third harmonic it leaves out); the outer two are stable and the
    middle one has a real multiplier above 1; every multiplier pair multiplies to exp(-delta T)."""
    flow, first_harmonic, T = _duffing_flow()
    amps = _harmonic_balance_amplitudes()
    assert len(amps) == 3
    verdicts = []
    for a in amps:
        phase = np.arctan2(DELTA * OMEGA, ALPHA - OMEGA ** 2 + 0.75 * BETA * a * a)
        x0 = np.array([a * np.cos(phase), a * OMEGA * np.sin(phase)])
        orbit = periodic_orbit(flow, x0, np.array([1.0, 1.0]), ShootingOptions(tol=1e-9))
        assert orbit.converged, orbit.history
        assert first_harmonic(orbit.x) == pytest.approx(a, rel=0.03)
        mu = floquet_multipliers(flow, orbit.x, np.array([1.0, 1.0]), ShootingOptions(multipliers=2))
        assert np.prod(mu).real == pytest.approx(np.exp(-DELTA * T), rel=1e-4)
        verdicts.append((stability(mu), mu))
    assert [v for v, _ in verdicts] == ["stable", "unstable", "stable"]
    mid = verdicts[1][1]
    assert abs(mid[0].imag) < 1e-9 and mid[0].real > 1.0  # a fold's real multiplier, not a flip


def _linear_support_rub_case(k_c):
    """The paper's engine on linear supports (Group2 springs) with the rub, as Figs 14-15."""
    from conftest import ENGINE

    from rotorstudy.solver import case_from_dict

    springs = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}
    return case_from_dict(dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(variant="linear", springs=springs),
                               rub=dict(enabled=True, k_c=k_c, n_blades=20, friction=0.3, gap=1e-6, depth=5e-6),
                               unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14]))


def test_engine_orbit_equals_the_settled_time_integration():
    """The paper's engine on linear supports with the rub (Figs 14a/15a, k_c = 1e9 N/m) at
    20100 rpm: from the settled state of the time integration, shooting on the full 304-state
    forcing-period map converges, its orbit equals the integration's within 0.1 % of the
    peak-to-peak, and it is stable."""
    from rotorstudy.solver import build_system, run_operating_point

    s = build_system(_linear_support_rub_case(1e9), 20100.0)
    rec, state = run_operating_point(s)
    assert rec.settling.settled
    flow, steps = engine_flow(s, state.angles)
    assert steps == int(float(s.forcing_period()) * s.steps_per_revolution)
    x0 = np.concatenate([state.q, state.v])
    scale = engine_scale(s, x0)
    orbit = periodic_orbit(flow, x0, scale, ShootingOptions(tol=1e-8))
    assert orbit.converged, orbit.history
    rec_dofs = s.assembly.dofs.indices(rec.dofs)
    ptp = np.ptp(rec.q, axis=0).max()
    assert np.abs(orbit.x[rec_dofs] - x0[rec_dofs]).max() < 1e-3 * ptp
    mu = floquet_multipliers(flow, orbit.x, scale, ShootingOptions(multipliers=6))
    assert stability(mu) == "stable"


def test_engine_period_doubling_where_the_sweep_turns_period_two():
    """Figs 14b/15b's case (linear supports, rub k_c = 2e8 N/m): the sweep records period-1 at
    24600 rpm and period-2 from 24750 rpm. Shooting finds the period-1 orbit on both sides; its
    largest multiplier is real and crosses -1 (a period doubling) inside that interval, located
    by bisection to 10 rpm; at 25050 rpm, labelled period-2 by the classifier from the time
    integration, the period-1 orbit is unstable by its multiplier below -1."""
    from rotorstudy.solver import build_system, run_operating_point
    from rotorstudy.orbits import bifurcation_type, locate_stability_change, orbit_at as orbit_at_of

    case = _linear_support_rub_case(2e8)
    s = build_system(case, 24600.0)
    rec, state = run_operating_point(s)
    assert rec.settling.settled
    orbit_at = orbit_at_of(engine_problem(case, state.angles, engine=s.engine))
    x = np.concatenate([state.q, state.v])
    _, mu_p2 = orbit_at(25050.0, x)
    assert bifurcation_type(mu_p2) == "period-doubling" and mu_p2[0].real < -1.05
    found = locate_stability_change(orbit_at, 24600.0, 25050.0, 10.0, x_lo=x)
    assert found["type"] == "period-doubling"
    assert 24600.0 < found["parameter"] < 24750.0
    assert found["interval"][1] - found["interval"][0] <= 10.0


def test_periodic_branch_dataset_and_its_bifurcation_table():
    """study.periodic_branch on the same case: every orbit converges, the verdict turns from
    stable to unstable once, and the table has that one period doubling, inside the grid step."""
    from conftest import ENGINE

    from rotorstudy.study.branches import periodic_branch

    springs = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}
    doc = dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(variant="linear", springs=springs),
               rub=dict(enabled=True, k_c=2e8), unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)],
               record_nodes=[5, 14])
    ds, rows = periodic_branch(doc, [24300.0, 24600.0, 24900.0, 25200.0], "branch")
    assert ds["converged"].values.tolist() == [1, 1, 1, 1]
    assert ds["stable"].values.tolist() == [1, 1, 0, 0]
    assert [r["type"] for r in rows] == ["period-doubling"]
    assert 24600.0 <= rows[0]["rpm"] <= 24900.0 and rows[0]["rpm_high"] - rows[0]["rpm_low"] <= 10.0
    assert ds["peak_to_peak"].attrs["units"] == "m" and np.all(ds["peak_to_peak"].values > 0)
    assert ds["multiplier_modulus"].sel(rpm=25200.0).max() > 1.0
    # the orbit at the sweeps' Poincare section is the settled sweep's point there (period 1)
    from rotorstudy.study.sweep import REGIME_DEFAULTS, sweep_chunk

    sweep = sweep_chunk(doc, [24300.0], 1200.0, "sweep", classification=REGIME_DEFAULTS)
    assert sweep["settled"].values[0] == 1
    swept = sweep["poincare_common"].sel(node=5, direction="y").values[0]
    orbit = ds["poincare_common"].sel(rpm=24300.0, node=5, direction="y").values
    assert orbit.shape == (1,) and np.isfinite(orbit).all()
    ptp = float(sweep["peak_to_peak"].sel(node=5, direction="y").values[0])
    assert np.nanmax(np.abs(swept - orbit[0])) < 2e-3 * ptp


@pytest.mark.parametrize("reduction", [None, {"max_frequency": 10000.0}], ids=["full", "reduced"])
def test_a_quasi_periodic_speed_has_a_complex_pair_outside_the_unit_circle(reduction):
    """Linear supports with a soft rub (k_c = 1e8 N/m, the rub-stiffness map's first value) at
    23400 rpm: the classifier labels the time integration at node 5 quasi-periodic, and the
    period-1 orbit that shooting finds there is unstable by a complex pair of multipliers
    outside the unit circle (a torus born at a Neimark-Sacker bifurcation), not by a real one."""
    from conftest import ENGINE

    from rotorstudy.analysis.regimes import REGIMES
    from rotorstudy.study.branches import periodic_branch
    from rotorstudy.study.sweep import REGIME_DEFAULTS, sweep_chunk

    springs = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}
    doc = dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(variant="linear", springs=springs),
               rub=dict(enabled=True, k_c=1e8, n_blades=20, friction=0.3, gap=1e-6, depth=5e-6),
               unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14],
               reduction=reduction)
    sweep = sweep_chunk(doc, [23400.0], 1200.0, "qp", classification=REGIME_DEFAULTS)
    assert REGIMES[int(sweep["regime_code"].sel(node=5).values[0])] == "quasi-periodic"
    ds, _ = periodic_branch(doc, [23400.0], "qp")
    assert ds["converged"].values[0] == 1
    modulus = ds["multiplier_modulus"].values[0]
    argument = ds["multiplier_argument"].values[0]
    outside = modulus > 1.0 + 1e-3
    assert outside.sum() == 2  # one pair
    assert np.all(np.abs(np.sin(argument[outside])) > 0.1)  # complex, not at +1 or -1
    assert np.isclose(argument[outside].sum(), 0.0, atol=1e-6)  # conjugates


def _duffing_flow_at():
    """The Duffing flow over one forcing period as a function of the forcing frequency."""

    def flow_at(x, w):
        def rhs(t, y):
            return [y[1], GAMMA * np.cos(w * t) - DELTA * y[1] - ALPHA * y[0] - BETA * y[0] ** 3]

        return solve_ivp(rhs, (0.0, 2 * np.pi / w), x, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]

    def first_harmonic(x, w):
        def rhs(t, y):
            return [y[1], GAMMA * np.cos(w * t) - DELTA * y[1] - ALPHA * y[0] - BETA * y[0] ** 3]

        T = 2 * np.pi / w
        t = np.linspace(0.0, T, 129)[:-1]
        y = solve_ivp(rhs, (0.0, T), x, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t).y[0]
        return 2 * abs(np.mean(y * np.exp(-1j * w * t)))

    return flow_at, first_harmonic


def _harmonic_balance_roots(w):
    k, c = ALPHA - w ** 2, 0.75 * BETA
    r = np.roots([c * c, 2 * k * c, k * k + (DELTA * w) ** 2, -GAMMA ** 2])
    r = np.sort(r[np.abs(r.imag) < 1e-12].real)
    return np.sqrt(r[r > 0])


def test_arclength_continuation_passes_both_folds_of_the_duffing_response():
    """Pseudo-arclength continuation along the forcing frequency follows the hardening Duffing
    oscillator's frequency response over its fold pair: the frequency turns back twice, at the
    harmonic-balance folds (closed form: where its amplitude equation gains two roots) within
    2 %; every orbit's first harmonic is a balance root within 3 %; the orbits between the folds
    are unstable by a real multiplier above 1 and those outside them stable."""
    flow_at, first_harmonic = _duffing_flow_at()
    grid = np.arange(0.8, 2.2, 1e-3)
    three = np.array([len(_harmonic_balance_roots(w)) == 3 for w in grid])
    hb_folds = sorted([grid[np.argmax(three)], grid[len(three) - 1 - np.argmax(three[::-1])]])
    a0 = _harmonic_balance_roots(0.8)[0]
    phase = np.arctan2(DELTA * 0.8, ALPHA - 0.64 + 0.75 * BETA * a0 * a0)
    x0 = np.array([a0 * np.cos(phase), a0 * 0.8 * np.sin(phase)])
    problem = OrbitProblem(flow_at, lambda x, w: np.array([1.0, 1.0]))
    options = ContinuationOptions(method="arclength", p_scale=0.1, ds=0.4, ds_max=0.8, locate_tol=1e-3,
                                  shooting=ShootingOptions(tol=1e-9, multipliers=2))
    branch = continuation(problem, x0, [0.8, 2.0], options)
    points, folds = branch.points, branch.folds
    assert points[-1].parameter > 2.0  # through to the end of the range
    assert len(folds) == 2
    upper, lower = sorted(folds)[::-1]
    assert upper == pytest.approx(hb_folds[1], rel=0.02)
    assert lower == pytest.approx(hb_folds[0], rel=0.02)
    for pt in points[::3]:
        a = first_harmonic(pt.x, pt.parameter)
        assert np.min(np.abs(_harmonic_balance_roots(pt.parameter) - a) / a) < 0.03
    # the middle branch: between the two turning points in arclength order
    p = np.array([pt.parameter for pt in points])
    turns = [i for i in range(1, len(p) - 1) if (p[i] - p[i - 1]) * (p[i + 1] - p[i]) < 0]
    assert len(turns) == 2
    for i, pt in enumerate(points):
        mu = pt.multipliers
        if turns[0] < i < turns[1]:
            assert stability(mu) == "unstable" and abs(mu[0].imag) < 1e-9 and mu[0].real > 1.0
        elif i < turns[0] - 1 or i > turns[1] + 1:
            assert stability(mu) == "stable"


def test_arclength_continuation_on_the_engine_follows_the_natural_branch():
    """On the engine (linear supports, k_c = 2e8 N/m, the reduced model) pseudo-arclength
    continuation from 24300 rpm follows the same orbits as shooting at fixed speeds: at the speeds
    it meets, the largest multiplier is the one shot there directly, and it carries the branch
    through the period doubling near 24650 rpm (not a fold: the speed keeps increasing)."""
    from conftest import ENGINE

    from rotorstudy.solver import build_system, case_from_dict, run_operating_point
    from rotorstudy.orbits import shoot

    springs = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}
    case = case_from_dict(dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(variant="linear", springs=springs),
                               rub=dict(enabled=True, k_c=2e8), unbalance=[dict(node=5, value=1e-5),
                                                                          dict(node=14, value=2e-5)],
                               record_nodes=[5, 14], reduction=dict(max_frequency=10000.0)))
    s = build_system(case, 24300.0)
    _, state = run_operating_point(s)
    x0 = np.concatenate([state.q, state.v])
    problem = engine_problem(case, state.angles, engine=s.engine)
    options = ContinuationOptions(method="arclength", p_scale=100.0, ds=2.0, ds_max=3.0, locate=False,
                                  shooting=ShootingOptions(multipliers=4))
    branch = continuation(problem, x0, [24300.0, 25000.0], options)
    points, folds = branch.points, branch.folds
    rpm = np.array([pt.parameter for pt in points])
    assert folds == [] and np.all(np.diff(rpm) > 0) and rpm[-1] > 25000.0
    largest = np.array([np.abs(pt.multipliers).max() for pt in points])
    assert largest[0] < 1.0 < largest[-1]  # through the period doubling
    for pt in (points[1], points[-1]):
        orbit, mu = shoot(problem, pt.parameter, pt.x, options.shooting)
        assert orbit.converged and orbit.newton_iterations <= 1  # already the orbit there
        assert np.abs(mu).max() == pytest.approx(np.abs(pt.multipliers).max(), rel=1e-3)


def test_a_change_whose_bisection_fails_is_kept_unresolved():
    """Shooting can fail inside a grid interval (the branch turns, or the guess is poor): the
    stability change is then reported over the grid interval, typed by its unstable side, with
    the reason, instead of the whole branch failing."""
    from rotorstudy.orbits import BranchPoint, stability_changes

    def orbit_at(p, guess):
        raise ValueError(f"shooting did not converge at {p:g}")

    pts = [BranchPoint(1.0, np.zeros(2), np.array([0.9 + 0j, 0.5]), True, 0.0, 1),
           BranchPoint(2.0, np.zeros(2), np.array([-1.2 + 0j, 0.5]), True, 0.0, 1)]
    (change,) = stability_changes(pts, orbit_at, 0.01)
    assert change["interval"] == (1.0, 2.0) and change["type"] == "period-doubling"
    assert change["note"].startswith("not located: shooting did not converge")


def test_duffing_period_doubling_cascade_in_the_published_windows():
    """The double-well Duffing oscillator x'' + 0.3 x' - x + x^3 = gamma cos(1.2 t), the classical
    example of Guckenheimer and Holmes (1983, Sec. 2.2: a period-1 attractor at gamma = 0.20,
    period 2 at 0.28, period 4 at 0.29): the period-1 orbit loses stability by a real multiplier
    through -1 (located by bisection between 0.20 and 0.28), the period-2 orbit it gives way to
    is stable at 0.28, and that one doubles again before 0.29 (a multiplier of the two-period
    map below -1)."""
    from rotorstudy.orbits import bifurcation_type, locate_stability_change

    w, damping = 1.2, 0.3
    period = 2 * np.pi / w

    def flow_at(gamma, periods=1):
        def rhs(t, y):
            return [y[1], gamma * np.cos(w * t) - damping * y[1] + y[0] - y[0] ** 3]

        def flow(x):
            for _ in range(periods):
                x = solve_ivp(rhs, (0.0, period), x, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
            return x

        return flow

    def orbit_at(gamma, guess, periods=1):
        flow = flow_at(gamma, periods)
        orbit = periodic_orbit(flow, guess, np.ones(2), ShootingOptions(tol=1e-10))
        assert orbit.converged, (gamma, orbit.history)
        return orbit.x, floquet_multipliers(flow, orbit.x, np.ones(2), ShootingOptions(multipliers=2))

    x = np.array([1.0, 0.0])
    settle = flow_at(0.20)
    for _ in range(100):  # onto the attractor in the right-hand well
        x = settle(x)
    x1, mu = orbit_at(0.20, x)
    assert stability(mu) == "stable"
    found = locate_stability_change(orbit_at, 0.20, 0.28, 1e-3, x_lo=x1)
    assert found["type"] == "period-doubling" and 0.20 < found["parameter"] < 0.28
    # the period-2 orbit at 0.28, from the period-1 orbit pushed off and settled
    p1, mu1 = orbit_at(0.28, x1)
    assert bifurcation_type(mu1) == "period-doubling" and stability(mu1) == "unstable"
    y, f = p1 + np.array([0.05, 0.0]), flow_at(0.28)
    for _ in range(200):
        y = f(y)
    y, mu2 = orbit_at(0.28, y, periods=2)
    assert np.abs(f(y) - y).max() > 0.1  # period 2, not the period-1 orbit
    assert stability(mu2) == "stable"
    y, mu4 = orbit_at(0.29, y, periods=2)
    assert bifurcation_type(mu4) == "period-doubling" and mu4[0].real < -1.0


def test_orbit_options_are_checked_once_and_name_the_key():
    import dataclasses

    with pytest.raises(ValueError, match="ShootingOptions.tol"):
        ShootingOptions(tol=0.0)
    with pytest.raises(ValueError, match="ShootingOptions.multipliers"):
        ShootingOptions(multipliers=2.5)
    with pytest.raises(ValueError, match="ContinuationOptions.method: 'pseudo'; allowed: natural, arclength"):
        ContinuationOptions(method="pseudo")
    with pytest.raises(dataclasses.FrozenInstanceError):
        ShootingOptions().tol = 1.0


def test_natural_and_arclength_continuation_share_one_interface():
    """The linear forced oscillator along its forcing frequency, below its first resonance:
    both methods return a Branch whose orbits are the closed-form response, stable, with no
    fold and no stability change."""
    A, b = _linear_oscillator()

    def flow_at(x, w):
        T = 2 * np.pi / w
        P = np.linalg.solve(1j * w * np.eye(4) - A, b).real
        return expm(A * T) @ (x - P) + P

    problem = OrbitProblem(flow_at, lambda x, w: np.ones(4))
    for method in ("natural", "arclength"):
        options = ContinuationOptions(method=method, p_scale=0.1, ds=0.5, ds_max=1.0,
                                      shooting=ShootingOptions(tol=1e-11, multipliers=4))
        branch = continuation(problem, np.zeros(4), [0.3, 0.4, 0.5], options)
        assert branch.folds == [] and branch.changes == []
        assert len(branch.points) >= 3 and all(pt.converged for pt in branch.points)
        for pt in branch.points:
            P = np.linalg.solve(1j * pt.parameter * np.eye(4) - A, b).real
            assert np.allclose(pt.x, P, atol=1e-9) and stability(pt.multipliers) == "stable"
        assert branch.points[-1].parameter >= 0.5 - 1e-12


def test_the_periodic_branch_study_can_follow_the_branch_by_arclength():
    """`orbits.method: arclength`: the branch study continues by pseudo-arclength over the grid's
    range (reduced model, linear supports, k_c = 2e8 N/m): every orbit converges, the speeds it
    visits cover the range in branch order, no fold is met there, and each orbit is the one
    natural continuation finds at its speed (largest multiplier within 1e-3)."""
    from conftest import ENGINE

    from rotorstudy.study.branches import periodic_branch

    springs = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}
    doc = dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(variant="linear", springs=springs),
               rub=dict(enabled=True, k_c=2e8), unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)],
               record_nodes=[5, 14], reduction=dict(max_frequency=10000.0))
    ds, _ = periodic_branch(doc, [24300.0, 24500.0], "arc", locate_tol=50.0, k=4, method="arclength")
    rpm = ds["rpm"].values
    assert ds["converged"].values.all() and len(rpm) >= 3
    assert rpm[0] == 24300.0 and rpm[-1] > 24500.0 and np.all(np.diff(rpm) > 0)
    assert ds.attrs["folds_rpm"] == "" and "arclength continuation" in ds.attrs["method"]
    natural, _ = periodic_branch(doc, [24300.0, float(rpm[1])], "nat", locate_tol=50.0, k=4)
    assert natural["multiplier_modulus"].values[1, 0] == pytest.approx(ds["multiplier_modulus"].values[1, 0], rel=1e-3)


def test_shooting_gives_up_on_a_map_without_a_fixed_point_when_it_stalls():
    """``x -> x + 1 + 0.5 sin x`` moves every point (no fixed point): without ``stall_updates``
    Newton takes all its updates; with 2 it stops at the first 2 updates that did not halve the
    residual, not converged, and on a map with a
    fixed point the stall rule changes nothing (quadratic convergence halves every update)."""
    def no_fixed_point(x):
        return x + 1.0 + 0.5 * np.sin(x)

    full = periodic_orbit(no_fixed_point, np.array([0.3]), np.ones(1), ShootingOptions(max_newton=12))
    stalled = periodic_orbit(no_fixed_point, np.array([0.3]), np.ones(1), ShootingOptions(max_newton=12, stall_updates=2))
    assert not full.converged and full.newton_iterations == 12
    h, n = stalled.history, stalled.newton_iterations
    assert not stalled.converged and n < 12 and stalled.flow_evaluations < full.flow_evaluations
    assert h[n] > 0.5 * h[n - 2] and all(h[k] <= 0.5 * h[k - 2] for k in range(2, n))  # the first stall ends it

    def contraction(x):
        return 0.5 * np.cos(x)

    a = periodic_orbit(contraction, np.array([2.0]), np.ones(1), ShootingOptions(tol=1e-12))
    b = periodic_orbit(contraction, np.array([2.0]), np.ones(1), ShootingOptions(tol=1e-12, stall_updates=1))
    assert a.converged and b.converged and a.newton_iterations == b.newton_iterations
    assert abs(b.x[0] - 0.5 * np.cos(b.x[0])) < 1e-12
    with pytest.raises(ValueError, match="ShootingOptions.stall_updates"):
        ShootingOptions(stall_updates=0)


def test_natural_continuation_restarts_where_the_problem_has_a_start_of_its_own():
    """A map with a fixed point at every parameter but in a band, where the problem says none
    attracts: it is asked at every parameter; the points in the band keep its note and nothing
    is shot there; after the band the branch is lost and the problem's own start is shot
    (``restarted``); elsewhere shooting from the branch is enough."""
    band = (0.4, 0.6)
    asked = []

    def flow_at(x, p):  # fixed point x* = 3 p, a contraction; none in the band
        if band[0] <= p <= band[1]:
            return x + 1.0 + 0.5 * np.sin(x)
        return 3.0 * p + 0.3 * (x - 3.0 * p)

    def restart_at(p):
        asked.append(p)
        if band[0] <= p <= band[1]:
            return None, "no periodic orbit attracts: chaotic (test)"
        return np.array([3.0 * p + 0.01]), "settled (test)"

    problem = OrbitProblem(flow_at, lambda x, p: np.ones(1), restart_at=restart_at)
    options = ContinuationOptions(shooting=ShootingOptions(tol=1e-12, multipliers=1, stall_updates=2), locate=False)
    branch = continuation(problem, np.array([0.0]), [0.1, 0.3, 0.5, 0.7, 0.9], options)
    pts = branch.points
    assert [pt.converged for pt in pts] == [True, True, False, True, True]
    assert [pt.restarted for pt in pts] == [False, False, False, True, False]
    assert pts[2].note.startswith("no periodic orbit attracts") and pts[2].flow_evaluations == 0
    assert asked == [0.1, 0.3, 0.5, 0.7, 0.9]
    assert pts[3].x[0] == pytest.approx(2.1, abs=1e-11) and pts[3].note == "settled (test)"
    assert pts[4].x[0] == pytest.approx(2.7, abs=1e-11)


def test_on_the_nonlinear_supports_the_orbit_needs_the_step_that_resolves_the_rings():
    """Fig 10a's case (Group 1 supports, 1 um clearance, no rub; reduced model) at 9000 rpm: at
    the study's step (256 per revolution, 267 at this speed by the case's largest step) the settled state's largest Lyapunov exponent is positive
    beyond 3 standard errors (the rolling elements' contacts unresolved), so the engine problem
    refuses a start there and says why; at 4096 it is zero within its error and the periodic
    orbit is found from the settled state, stable (benchmarks/ring_rattling.py: the rings' motion
    has converged under refinement)."""
    from conftest import ENGINE

    from rotorstudy.orbits import shoot
    from rotorstudy.solver import case_from_dict
    from rotorstudy.solver.engine_orbits import EngineOrbits

    springs = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [1e8, 2.5e7, 2.5e7, 2.5e7, 1e8, 2.5e7])}
    doc = dict(engine=str(ENGINE), speed_ratio=1.5, bearing_clearance=1e-6,
               supports=dict(variant="nonlinear", springs=springs, sfds=["sfd2", "sfd3", "sfd4", "sfd6"]),
               unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14],
               reduction=dict(max_frequency=10000.0))
    coarse = EngineOrbits(case_from_dict(doc, "coarse"), np.zeros(2))
    x, note = coarse.restart(9000.0)
    steps = coarse.system(9000.0).steps_per_revolution  # 256, or more where the case's max_time_step asks
    assert x is None and note.startswith("no periodic orbit attracts: chaotic") and f"at {steps} steps" in note
    fine_doc = dict(doc, integration=dict(steps_per_revolution=4096))
    fine = EngineOrbits(case_from_dict(fine_doc, "fine"), np.zeros(2))
    x, note = fine.restart(9000.0)
    assert x is not None and "at 4096 steps" in note
    state, verdict, lyap = fine.settled(9000.0)
    assert verdict == "settled" and not lyap.positive()
    assert int(round(state.t / fine.system(9000.0).dt)) % (30 * 4096) == 0  # whole forcing periods: the section
    orbit, mu = shoot(fine.problem(), 9000.0, x, ShootingOptions(multipliers=2, stall_updates=3))
    assert orbit.converged and orbit.newton_iterations <= 4 and stability(mu) == "stable"


def test_the_orbit_state_table_says_what_the_whole_state_is():
    """Per speed of a branch: a converged orbit is periodic; a speed the problem called chaotic
    is the sweep's periodic_at_nodes in its words ('periodic at the recorded nodes, irregular in the
    full state', chaotic) where the sweep labels every
    node period-n there, and chaotic where it does not; a failed solve with an exponent not
    positive is unknown. The sweep's labels are read at the branch's speeds, its first branch."""
    import xarray as xr

    from rotorstudy.analysis.regimes import REGIMES
    from rotorstudy.study.branches import orbit_state_rows

    rpm = np.array([9000.0, 10800.0, 12600.0, 14400.0])
    branch = xr.Dataset(coords={"rpm": rpm, "multiplier": np.arange(2)})
    branch["state"] = ("rpm", np.array(["stable periodic orbit", "chaotic: no periodic orbit attracts",
                                        "chaotic: no periodic orbit attracts", "shooting did not converge"]))
    branch["multiplier_modulus"] = (("rpm", "multiplier"), np.array([[0.78, 0.1], [np.nan] * 2, [np.nan] * 2,
                                                                      [np.nan] * 2]))
    branch["lyapunov_exponent"] = ("rpm", np.array([-7.0, 130.0, 210.0, 20.0]))
    branch["lyapunov_standard_error"] = ("rpm", np.array([9.0, 30.0, 40.0, 15.0]))
    branch["settled_verdict"] = ("rpm", np.array(["settled", "steady_irregular", "steady_irregular", "settled"]))
    branch["note"] = ("rpm", np.array(["", "no periodic orbit attracts: chaotic (...)", "no periodic orbit attracts", ""]))
    sweep_rpm = 9000.0 + 900.0 * np.arange(7)
    codes = np.full((1, len(sweep_rpm), 2), REGIMES.index("period-1"))
    codes[0, 4, 1] = REGIMES.index("chaotic")  # 12600 rpm, node 14
    sweep = xr.Dataset(coords={"branch": ["up"], "rpm": sweep_rpm, "node": [5, 14]})
    sweep["regime_code"] = (("branch", "rpm", "node"), codes)
    rows = orbit_state_rows(branch, sweep)
    assert [r["full_state"] for r in rows] == [
        "periodic", "periodic at the recorded nodes, irregular in the full state (chaotic: its exponent positive)",
        "chaotic",
        "unknown: shooting did not converge and the exponent is not positive beyond its error"]
    assert rows[0]["largest_multiplier"] == 0.78 and np.isnan(rows[1]["largest_multiplier"])
    assert rows[2]["sweep_regimes"] == "node 5: period-1; node 14: chaotic" and rows[1]["lyapunov_per_s"] == 130.0
    assert orbit_state_rows(branch, None)[1]["full_state"] == "chaotic"  # no sweep: nothing said of the nodes
    # one story per speed: the routes table's branch points name 10800 rpm as the sweep and this table do
    from rotorstudy.comparison import route_rows
    from rotorstudy.study.branches import branch_points

    branch["converged"] = ("rpm", np.array([1, 0, 0, 0], dtype=np.int8))
    points = branch_points(branch, 1.0, sweep)
    assert points[1]["state"].startswith(rows[1]["full_state"]) and "Lyapunov exponent 130" in points[1]["state"]
    assert points[2]["state"].startswith("chaotic: no periodic orbit attracts")
    assert branch_points(branch, 1.0)[1]["state"].startswith("chaotic: no periodic orbit attracts")
    row = route_rows("fig10a", "s", [dict(rpm=10800, route="period-doubling")], [], 1.0, (9000.0, 9000.0), points)[0]
    assert row["verdict"] == ("no stability change on the branch; at the branch's nearest speed: periodic at the "
                              "recorded nodes, irregular in the full state")


def test_the_power_off_a_periods_harmonics_finds_a_second_frequency_and_names_subharmonics():
    """off_harmonic_line: a signal of a period's harmonics has no power off them (to rounding);
    one with a line at 15.443 orders carries that line's share there, found to 1e-3 orders, not
    a subharmonic; a line at 15.5 or 15 + 1/3 orders is named the subharmonic 1/2 or 1/3; the
    resolution is the record's bin (period / duration)."""
    from rotorstudy.analysis.signals import off_harmonic_line

    T, periods = 0.044, 51
    dt = T / 512
    t = np.arange(512 * periods) * dt
    base = np.cos(2 * np.pi * 3 * t / T) + 0.5 * np.cos(2 * np.pi * 30 * t / T + 0.3)
    clean = off_harmonic_line(base, dt, T)
    assert clean.share < 1e-8 and clean.resolution == pytest.approx(1.0 / periods)
    for order, fraction in [(15.443, None), (15.5, (1, 2)), (15.0 + 1.0 / 3.0, (1, 3)), (7.75, (1, 4))]:
        line = off_harmonic_line(base + 0.3 * np.cos(2 * np.pi * order * t / T + 1.0), dt, T)
        power_share = 0.3**2 / (1.0 + 0.5**2 + 0.3**2)
        assert line.share == pytest.approx(power_share, rel=0.05), order
        assert abs(line.order - order) < 1e-3 and abs(line.nu - min(order % 1, 1 - order % 1)) < 1e-3
        assert line.near_fraction(4) == fraction, order


def test_the_longer_test_decides_a_speed_neither_shooting_nor_the_first_exponent_does():
    """orbit_state on a failed solve whose first exponent is not positive beyond 3 errors, with
    the longer test's numbers: positive longer exponent -> chaotic; a second frequency away from
    p/q (q <= 4) with the exponent zero within its errors -> quasi-periodic, but with the exponent
    negative beyond them -> still undecided (a transient decaying); a line at 1/2 -> subharmonic;
    too little power off the harmonics -> undecided. Without the longer test, undecided."""
    from types import SimpleNamespace

    from rotorstudy.analysis.signals import OffHarmonicLine
    from rotorstudy.solver.engine_orbits import LongerTest
    from rotorstudy.solver.lyapunov import LyapunovEstimate
    from rotorstudy.study.branches import ORBIT_STATES, orbit_state

    def lyap(mean, err):
        return LyapunovEstimate(mean, err, np.array([mean]), 0.1, 4096)

    failed = SimpleNamespace(converged=False)
    settled = (object(), "unsettled", lyap(4.2, 29.4))  # 40950 rpm of norub_g1_c1um: 64 revolutions say nothing

    def longer(mean, err, share, nu):
        lines = {(5, "x"): OffHarmonicLine(0.01, 30.088, 0.088, 0.0196),
                 (14, "x"): OffHarmonicLine(share, 15.0 + nu, nu, 0.0196)}
        return LongerTest(lyap(mean, err), lines, 1536.0)

    assert orbit_state(failed, "", settled, 3.0) == ORBIT_STATES[4]
    assert orbit_state(failed, "", settled, 3.0, longer(51.7, 7.7, 0.01, 0.1)) == ORBIT_STATES[3]
    assert orbit_state(failed, "", settled, 3.0, longer(-4.7, 2.9, 0.23, 0.443)) == ORBIT_STATES[6]
    assert orbit_state(failed, "", settled, 3.0, longer(-40.0, 2.9, 0.23, 0.443)) == ORBIT_STATES[4]
    assert orbit_state(failed, "", settled, 3.0, longer(-40.0, 2.9, 0.23, 0.49)) == ORBIT_STATES[7]
    assert orbit_state(failed, "", settled, 3.0, longer(-4.7, 2.9, 0.02, 0.443)) == ORBIT_STATES[4]
    assert longer(-4.7, 2.9, 0.23, 0.443).strongest[0] == (14, "x")


def test_the_longer_test_of_a_settled_periodic_state_finds_no_second_frequency():
    """EngineOrbits.longer_test on the linear supports (reduced model, 64 steps per revolution,
    short runs): the record spans its revolutions at every recorded DOF, the exponent is
    negative beyond two errors (the slowest decay) and a periodic state's power off the forcing
    harmonics is far below the share that would call a second frequency; kept per speed."""
    from conftest import ENGINE

    from rotorstudy.solver import case_from_dict
    from rotorstudy.solver.engine_orbits import EngineOrbits
    from rotorstudy.study.branches import SECOND_FREQUENCY_SHARE

    doc = dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(variant="linear", sfds=[]),
               unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14],
               reduction=dict(max_frequency=10000.0), integration=dict(steps_per_revolution=64))
    orbits = EngineOrbits(case_from_dict(doc, "linear"), np.zeros(2), longer_revolutions=40.0, longer_windows=4,
                          longer_record_revolutions=150.0)
    test = orbits.longer_test(9000.0)
    assert test.revolutions == pytest.approx(150.0, abs=1.0) and set(test.lines) == {(5, "x"), (5, "y"), (14, "x"), (14, "y")}
    assert test.lyapunov.exponent < -2.0 * test.lyapunov.standard_error and len(test.lyapunov.window_exponents) == 4
    assert test.strongest[1].share < 0.1 * SECOND_FREQUENCY_SHARE
    assert orbits.longer_test(9000.0) is test
    with pytest.raises(ValueError, match="longer_revolutions"):
        EngineOrbits(case_from_dict(doc, "linear"), np.zeros(2), longer_revolutions=600.0, longer_record_revolutions=300.0)
