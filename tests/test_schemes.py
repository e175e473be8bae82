"""The time schemes (solver/schemes.py): their closed-form amplification of a linear oscillator,
and the step loop run by each scheme's constants against its dense one-step map."""
import numpy as np
import pytest

from rotorstudy.solver import build_system, case_from_dict
from rotorstudy.solver.case import CaseError
from rotorstudy.solver.schemes import SCHEMES, GeneralizedAlpha, HHTAlpha
from rotorstudy.solver.state import State
from rotorstudy.solver.stepping import advance

from test_solver import linear_engine


def _principal(scheme, omega_dt):
    """The oscillatory eigenvalue pair's member with positive argument."""
    lam = np.linalg.eigvals(scheme.amplification(omega_dt))
    return lam[np.argmax(lam.imag)]


def _damping_ratio(scheme, omega_dt):
    """The scheme's algorithmic damping ratio of an undamped oscillator: ``-ln|lambda| / arg lambda``."""
    lam = _principal(scheme, omega_dt)
    return -np.log(abs(lam)) / np.angle(lam)


@pytest.mark.parametrize("kind", list(SCHEMES))
@pytest.mark.parametrize("rho", [0.5, 0.8, 1.0])
def test_the_spectral_radius_at_infinite_frequency_is_rho_inf(kind, rho):
    scheme = SCHEMES[kind](rho)
    # a double root there (the schemes' optimal parameters): its computed modulus is off by ~sqrt(eps)
    radius = np.abs(np.linalg.eigvals(scheme.amplification(1e7))).max()
    assert abs(radius - rho) < 1e-4
    # and unconditionally stable: no frequency amplifies
    for w in np.geomspace(1e-3, 1e4, 60):
        assert np.abs(np.linalg.eigvals(scheme.amplification(w))).max() <= 1.0 + 1e-6


@pytest.mark.parametrize("scheme", [GeneralizedAlpha(0.5), HHTAlpha(0.7)], ids=["generalized_alpha", "hht_alpha"])
def test_both_are_second_order_in_the_phase(scheme):
    """The principal root against ``exp(i omega dt)``: the local error falls 8-fold per halving."""
    err = [abs(_principal(scheme, w) - np.exp(1j * w)) for w in (0.04, 0.02)]
    assert 7.0 < err[0] / err[1] < 9.0, err


def test_both_damp_to_third_order_and_generalized_alpha_less_at_low_frequency():
    """The algorithmic damping of an undamped oscillator at small ``omega dt``: third order for
    both (second-order accurate schemes; Newmark's with gamma > 1/2 would be first order), falling
    8-fold per halving; at the same rho_inf generalized-alpha damps the low frequencies less than
    HHT-alpha (what Chung and Hulbert designed it for: here about 5 times less at rho_inf 0.7)."""
    hht, ga = HHTAlpha(0.7), GeneralizedAlpha(0.7)
    for scheme in (hht, ga):
        assert 7.9 < _damping_ratio(scheme, 0.02) / _damping_ratio(scheme, 0.01) < 8.1
        assert _damping_ratio(scheme, 0.01) > 0  # it dissipates, never amplifies
    assert _damping_ratio(ga, 0.02) < 0.3 * _damping_ratio(hht, 0.02)


def test_the_constants_of_the_family():
    """rho_inf = 1 is the trapezoidal rule's gamma and beta for both; HHT-alpha has alpha_m = 0."""
    assert np.allclose(GeneralizedAlpha(1.0).parameters(), (0.5, 0.5, 0.5, 0.25))
    assert np.allclose(HHTAlpha(1.0).parameters(), (0.0, 0.0, 0.5, 0.25))
    assert np.allclose(HHTAlpha(0.6).parameters(), (0.0, 0.25, 0.75, 0.390625))
    with pytest.raises(ValueError, match="allowed: 0.5 to 1"):
        HHTAlpha(0.4)


@pytest.mark.parametrize("scheme", ["generalized_alpha", "hht_alpha"])
def test_the_step_loop_runs_the_scheme_of_the_case(tmp_path, scheme):
    """A damped linear engine without loads, free from a smooth deflection: 300 steps of the
    compiled loop equal the dense one-step map of the case's scheme to the 300th power (built from
    its equations with M, Ct and K) to 1e-9 of the start."""
    eng = linear_engine(tmp_path, damped=True)
    case = case_from_dict(dict(engine=str(eng), supports=dict(variant="linear"),
                               integration=dict(steps_per_revolution=64, rho_inf=0.7, scheme=scheme)))
    s = build_system(case, 6000.0)
    a = s.assembly
    n, dt = s.n, s.dt
    am, af, gamma, beta = SCHEMES[scheme](0.7).parameters()
    eye, zero = np.eye(n), np.zeros((n, n))
    lhs = np.block([[(1 - af) * a.K, (1 - af) * s.Ct, (1 - am) * a.M],
                    [eye, zero, -beta * dt * dt * eye], [zero, eye, -gamma * dt * eye]])
    rhs = np.block([[-af * a.K, -af * s.Ct, -am * a.M],
                    [eye, dt * eye, (0.5 - beta) * dt * dt * eye], [zero, eye, (1 - gamma) * dt * eye]])
    G = np.linalg.solve(lhs, rhs)
    rng = np.random.default_rng(5)
    q0 = np.linalg.solve(a.K, rng.normal(size=n) * 100.0)
    x = np.concatenate([q0, np.zeros(n), np.linalg.solve(a.M, -a.K @ q0)])
    st = State(0.0, x[:n].copy(), x[n:2 * n].copy(), x[2 * n:].copy(), np.zeros(len(s.omegas)))
    advance(s, st, 300)
    expected = np.linalg.matrix_power(G, 300) @ x
    assert np.abs(st.q - expected[:n]).max() <= 1e-9 * np.abs(q0).max()
    assert np.abs(st.q).max() > 1e-3 * np.abs(q0).max()  # not trivially zero


def test_a_scheme_outside_its_range_is_refused_naming_the_key(tmp_path):
    eng = linear_engine(tmp_path, damped=True)
    with pytest.raises(CaseError, match=r"integration\.rho_inf: 0\.3 for the hht_alpha scheme; allowed: 0\.5 to 1"):
        case_from_dict(dict(engine=str(eng), integration=dict(scheme="hht_alpha", rho_inf=0.3)), "case.yaml")
    with pytest.raises(CaseError, match=r"integration\.scheme"):
        case_from_dict(dict(engine=str(eng), integration=dict(scheme="bathe")), "case.yaml")
