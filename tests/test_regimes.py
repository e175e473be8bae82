"""Regime indicators on systems with known answers."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorstudy.analysis import amplitude_spectrum
from rotorstudy.analysis.regimes import (classify, incommensurate_peaks, lyapunov_flow, lyapunov_map,
                                         poincare_period, regime_intervals, zero_one_test)


def logistic(r):
    return lambda x: r * x * (1 - x)


def logistic_orbit(r, n=2000, discard=2000, x0=0.3):
    x = x0
    for _ in range(discard):
        x = r * x * (1 - x)
    out = np.empty(n)
    for i in range(n):
        x = r * x * (1 - x)
        out[i] = x
    return out


@pytest.mark.parametrize("r, period", [(2.8, 1), (3.2, 2), (3.5, 4)])
def test_logistic_periodic_windows(r, period):
    x = logistic_orbit(r)
    n, spread = poincare_period(x, np.ptp(x) or 1.0)
    assert n == period
    assert lyapunov_map(logistic(r), 0.3) < 0
    assert zero_one_test(x[:1000]) < 0.2


def test_logistic_chaos_at_r4_has_exponent_ln2():
    x = logistic_orbit(4.0, discard=100)
    assert poincare_period(x, np.ptp(x))[0] == 0
    lam = lyapunov_map(logistic(4.0), 0.3, n=20000)
    assert lam == pytest.approx(np.log(2.0), abs=0.03)
    assert zero_one_test(x[:1500]) > 0.9
    assert classify(0, zero_one_test(x[:1500]), lam) == "chaotic"


def duffing_sections(gamma, periods=200, discard=300, delta=0.3, omega=1.2):
    """Double-well Duffing x'' + delta x' - x + x^3 = gamma cos(omega t), once per forcing period."""
    T = 2 * np.pi / omega
    f = lambda t, y: [y[1], -delta * y[1] + y[0] - y[0] ** 3 + gamma * np.cos(omega * t)]
    ts = T * np.arange(discard, discard + periods)
    sol = solve_ivp(f, (0, ts[-1]), [1.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-12, t_eval=ts)
    return sol.y.T


@pytest.mark.parametrize("gamma, period", [(0.20, 1), (0.28, 2)])
def test_duffing_periodic_and_period_doubled(gamma, period):
    p = duffing_sections(gamma)
    n, _ = poincare_period(p, 1.0)  # tolerance relative to the response amplitude, about 1
    assert n == period


def test_duffing_chaotic():
    p = duffing_sections(0.50, periods=600)
    assert poincare_period(p, 1.0)[0] == 0
    assert zero_one_test(p[:, 0]) > 0.8

    def advance(y, T, omega=1.2):
        # the phase of the forcing is carried as a third state
        f = lambda t, z: [z[1], -0.3 * z[1] + z[0] - z[0] ** 3 + 0.5 * np.cos(z[2]), omega]
        return solve_ivp(f, (0, T), y, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]

    y0 = np.array([*p[-1], 0.0])
    lam = lyapunov_flow(advance, y0, 2 * np.pi / 1.2, 150, weights=[1.0, 1.0, 0.0])
    assert lam > 0.05


def test_two_tone_is_quasi_periodic():
    t = np.arange(0, 400, 0.05)
    x = np.sin(2 * np.pi * t) + 0.5 * np.sin(2 * np.pi * np.sqrt(2) * t)
    sections = x[::20]  # once per period of the first tone
    n, _ = poincare_period(sections, np.ptp(x))
    assert n == 0
    f, a = amplitude_spectrum(t, x)
    assert incommensurate_peaks(f, a, f0=1.0) >= 1
    k = zero_one_test(sections)
    assert k < 0.5
    assert classify(n, k) == "quasi-periodic"


def test_linear_damped_forced_oscillator_is_period1_with_negative_exponent():
    zeta, wn, w = 0.05, 2.0, 1.3

    def rhs(t, y):
        return [y[1], -2 * zeta * wn * y[1] - wn**2 * y[0] + np.cos(y[2]), w]

    def advance(y, T):
        return solve_ivp(rhs, (0, T), y, method="DOP853", rtol=1e-10, atol=1e-13).y[:, -1]

    T = 2 * np.pi / w
    y = np.array([0.3, 0.0, 0.0])
    y = advance(y, 150 * T)
    sec = [y[:2]]
    for _ in range(30):
        y = advance(y, T)
        sec.append(y[:2])
    sec = np.array(sec)
    n, spread = poincare_period(sec, 1.0)
    assert n == 1 and spread < 1e-6
    lam = lyapunov_flow(advance, y, T, 20, weights=[1.0, 1.0, 0.0])
    assert lam == pytest.approx(-zeta * wn, rel=0.05)


def test_regime_intervals():
    assert regime_intervals([1, 2, 3, 4], ["period-1", "period-1", "chaotic", "period-1"]) == [
        (1, 2, "period-1"), (3, 3, "chaotic"), (4, 4, "period-1")]


def test_paper_routes_beside_the_located_bifurcations():
    """Each named route gets the nearest located change of its crossing type, in the figure's own
    rotor speed; routes that are not local bifurcations, or lie outside the branch, say so."""
    from rotorstudy.comparison import route_rows

    changes = [dict(rpm="24650", type="period-doubling", largest_multiplier_low="0.98", largest_multiplier_high="1.02"),
               dict(rpm="25300", type="period-doubling", largest_multiplier_low="1.01", largest_multiplier_high="0.99"),
               dict(rpm="36100", type="Neimark-Sacker", largest_multiplier_low="0.99", largest_multiplier_high="1.04")]
    routes = [dict(rpm=16000, route="period-doubling"), dict(rpm=17000, route="inverse period-doubling"),
              dict(rpm=24000, route="Neimark-Sacker"), dict(rpm=20000, route="explosive"),
              dict(rpm=30000, route="period-doubling")]
    rows = route_rows("fig15a", "s", routes, changes, speed_factor=2 / 3, branch_range=(4200.0, 28200.0))
    pd, inverse, ns, explosive, outside = rows
    assert pd["ours_rpm"] == pytest.approx(24650 * 2 / 3) and pd["verdict"] == "same type, within 10 %"
    assert pd["ours_sense"] == "loses stability with speed" and pd["difference_rpm"] == pytest.approx(24650 * 2 / 3 - 16000)
    assert inverse["ours_rpm"] == pytest.approx(25300 * 2 / 3) and inverse["ours_sense"] == "regains stability with speed"
    assert ns["ours_type"] == "Neimark-Sacker" and ns["ours_rpm"] == pytest.approx(36100 * 2 / 3)
    assert "not a local bifurcation" in explosive["verdict"] and np.isnan(explosive["ours_rpm"])
    assert outside["verdict"].startswith("outside")
    assert route_rows("f", "s", routes[:1], [], 1.0, (0.0, 1e5))[0]["verdict"].startswith("no stability change")
    assert route_rows("f", "s", routes[:1], None, 1.0, None)[0]["verdict"] == "no periodic branch computed for this study"
    # within 10 % of the paper's speed; the branch's nearest speed and what is there beside it
    points = [dict(rpm=15000.0, state="stable periodic orbit (|mu|max 0.8)"),
              dict(rpm=16800.0, state="chaotic: no periodic orbit attracts (Lyapunov exponent 200 +- 40 1/s)"),
              dict(rpm=26000.0, state="stable periodic orbit (|mu|max 0.5)")]
    row = route_rows("f", "s", [dict(rpm=24000, route="period-doubling")], changes[:1], 1.0, (0.0, 1e5), points)[0]
    assert row["verdict"] == "same type, within 10 %" and row["nearest_rpm"] == 26000.0
    row = route_rows("f", "s", [dict(rpm=20000, route="period-doubling")], changes[:1], 1.0, (0.0, 1e5), points)[0]
    assert row["verdict"].startswith("same type, more than 10 % away; no periodic orbit attracts at the branch's nearest")
    assert row["difference_rpm"] == pytest.approx(4650.0)
    row = route_rows("f", "s", [dict(rpm=16000, route="Neimark-Sacker")], [], 1.0, (0.0, 1e5), points)[0]
    assert row["nearest_rpm"] == 16800.0 and row["nearest_state"].startswith("chaotic")
    assert row["verdict"] == "no stability change on the branch; no periodic orbit attracts at the branch's nearest speed (chaotic)"
    row = route_rows("f", "s", [dict(rpm=15500, route="Neimark-Sacker")], changes, 1.0, (0.0, 1e5), points)[0]
    assert row["verdict"] == "same type, more than 10 % away; the orbit is stable at the branch's nearest speed"
    assert row["ours_type"] == "Neimark-Sacker" and row["nearest_rpm"] == 15000.0
    row = route_rows("f", "s", [dict(rpm=15500, route="fold")], changes, 1.0, (0.0, 1e5), points)[0]
    assert row["verdict"] == "no change of this type; the orbit is stable at the branch's nearest speed"
    row = route_rows("f", "s", [dict(rpm=27000, route="fold")], changes, 1.0, (0.0, 1e5), points)[0]
    assert row["verdict"] == "outside the speeds of the branch" and row["nearest_rpm"] == 26000.0


@pytest.mark.parametrize("n", [40, 360, 1441])
def test_the_compiled_zero_one_correlations_are_their_numpy_twin(n):
    """The 0-1 test's K per frequency from the kernel equals the readable NumPy twin to rounding,
    for a regular, a random-walk and a noise signal (K near 0, between, near 1)."""
    from rotorstudy.analysis.regimes import zero_one_correlations_reference
    from rotorstudy.analysis.zero_one import zero_one_correlations

    rng = np.random.default_rng(3)
    c = np.random.default_rng(0).uniform(np.pi / 5, 4 * np.pi / 5, 32)
    for x in (np.sin(0.37 * np.arange(n)) + 0.2, np.cumsum(rng.standard_normal(n)), rng.standard_normal(n)):
        x = (x - x.mean()) / x.std()
        fast = zero_one_correlations(x, c, n // 10)
        slow = zero_one_correlations_reference(x, c, n // 10)
        assert fast.shape == (32,)
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12)
