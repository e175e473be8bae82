"""The exact tangent of a generalized-alpha step (solver/tangent.py): against its dense NumPy
twin, against finite differences of the flow map on a smooth case, and on a linear engine
against the discrete map's own power and the continuous eigenvalues."""
import numpy as np
import pytest

from rotorstudy.solver import build_system, case_from_dict
from rotorstudy.solver.engine_orbits import engine_flow, engine_flow_jvp, forcing_period_steps
from rotorstudy.solver.state import start_state
from rotorstudy.solver.stepping import advance
from rotorstudy.solver.tangent_reference import step_tangent_reference

from test_steady_state import ENGINE

SFDS = ["sfd2", "sfd3", "sfd4", "sfd6"]


def _system(supports, rub, rpm, reduced=False, steps=256, scheme=None):
    integration = dict(steps_per_revolution=steps, **(scheme or {}))
    doc = dict(engine=str(ENGINE), speed_ratio=1.5, bearing_clearance=1e-6,
               supports=dict(variant=supports, sfds=[] if supports == "linear" else SFDS),
               unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5],
               rub=dict(enabled=rub, k_c=1e9), integration=integration)
    if reduced:
        doc["reduction"] = {"max_frequency": 10000.0}
    return build_system(case_from_dict(doc), rpm)


def _vectors(n, k=2, seed=0):
    rng = np.random.default_rng(seed)
    return rng.standard_normal((k, 3 * n)) * np.concatenate([np.full(n, 1e-6), np.full(n, 1e-3), np.full(n, 1.0)])


def _compiled(system, state, dx, steps, one_by_one=False, newton_tol=1e-13):
    n = system.n
    st = state.copy()
    dq, dv, da = dx[:, :n].copy(), dx[:, n:2 * n].copy(), dx[:, 2 * n:].copy()
    for _ in range(steps if one_by_one else 1):
        advance(system, st, 1 if one_by_one else steps, newton_tol=newton_tol, tangent=(dq, dv, da))
    return np.hstack([dq, dv, da])


@pytest.mark.parametrize("reduced", [False, True], ids=["full", "reduced"])
def test_the_compiled_tangent_is_its_reference_twin(reduced):
    """Linear supports + rub (sparse form on the full model, fused on the reduced one): 20 steps
    of the compiled tangent equal the dense twin's to 1e-9."""
    system = _system("linear", True, 21000.0, reduced)
    state = start_state(system)
    advance(system, state, 1500)
    dx = _vectors(system.n)
    ref = step_tangent_reference(system, state, dx, steps=20)
    got = _compiled(system, state, dx, 20)
    assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max()


def test_the_tangent_on_the_nonlinear_supports_is_its_twin():
    """Bearings, SFDs (with their films' position stiffness) and the rub: one and five steps of
    the compiled tangent equal the dense twin to 1e-8, the primal steps taken alike (one at a
    time) and converged to 1e-16 m. Converged to 1e-13 m they differ by 2e-8 and 2e-6: the two
    evaluate the Jacobians at the converged point as each computes it (the link solve's ``r``, the
    twin's ``B^T q1``), and a rolling element near its contact onset, whose Hertz stiffness goes
    as the square root of its tiny deflection, turns that 1e-13 m into a percent of its stiffness."""
    system = _system("nonlinear", True, 21000.0)
    state = start_state(system)
    advance(system, state, 1500)
    dx = _vectors(system.n)
    for steps in (1, 5):
        ref = step_tangent_reference(system, state, dx, steps=steps, newton_tol=1e-16)
        got = _compiled(system, state, dx, steps, one_by_one=True, newton_tol=1e-16)
        assert np.abs(got - ref).max() <= 1e-8 * np.abs(ref).max(), steps


def test_the_tangent_is_the_derivative_of_the_flow_map():
    """On a smooth case (linear supports + rub) the tangent of the flow map over a forcing
    period (consistent accelerations at the section) equals central differences to 1e-6,
    without a difference step of its own; the tangent of the consistent acceleration equals its
    differences to 1e-9."""
    system = _system("linear", True, 21000.0, reduced=True)
    state = start_state(system)
    advance(system, state, 3000)
    x = np.concatenate([state.q, state.v])
    angles = np.asarray(state.angles, float)
    flow, _ = engine_flow(system, angles)
    jvp = engine_flow_jvp(system, angles)
    rng = np.random.default_rng(3)
    n = system.n
    for _ in range(2):
        d = rng.standard_normal(2 * n) * np.concatenate([np.full(n, 1e-6), np.full(n, 1e-6 * system.reference_omega)])
        _, jd = jvp(x, d[None, :])
        # differences of 1e-10 and 1e-11 m: at 1e-9 m some blade's contact already begins or
        # ends within the period (the differences then miss the tangent by 0.3 %)
        errors = []
        for h in (1e-4, 1e-5):
            fd = (flow(x + h * d) - flow(x - h * d)) / (2 * h)
            errors.append(np.abs(jd[0] - fd).max() / np.abs(fd).max())
        assert min(errors) <= 1e-6, errors
        da = system.acceleration_tangent(state.q, state.v, angles, d[:n], d[n:])[0]
        h = 1e-4
        fd_a = (system.acceleration(state.q + h * d[:n], state.v + h * d[n:], angles)
                - system.acceleration(state.q - h * d[:n], state.v - h * d[n:], angles)) / (2 * h)
        assert np.abs(da - fd_a).max() <= 1e-9 * np.abs(fd_a).max()


def _amplification_matrix(system):
    """The step of a linear engine (no links) by the case's scheme of the generalized-alpha family
    as the 3n x 3n map of ``(q, v, a)``, from the scheme's equations (Chung and Hulbert 1993) by
    dense algebra, with the scheme's ``(alpha_m, alpha_f, gamma, beta)``."""
    from rotorstudy.solver.schemes import time_scheme

    M, K, Ct = system.assembly.M, system.assembly.K, system.Ct
    n, dt = system.n, system.dt
    am, af, gamma, beta = time_scheme(system.case.integration).parameters()
    I, Z = np.eye(n), np.zeros((n, n))
    # unknowns (q1, v1, a1): the balance at the intermediate instants and the Newmark relations
    lhs = np.block([[(1 - af) * K, (1 - af) * Ct, (1 - am) * M],
                    [I, Z, -beta * dt * dt * I],
                    [Z, I, -gamma * dt * I]])
    rhs = np.block([[-af * K, -af * Ct, -am * M],
                    [I, dt * I, (0.5 - beta) * dt * dt * I],
                    [Z, I, (1 - gamma) * dt * I]])
    return np.linalg.solve(lhs, rhs)


@pytest.mark.parametrize("scheme", [None, dict(scheme="hht_alpha", rho_inf=0.8)], ids=["generalized_alpha", "hht_alpha"])
def test_on_a_linear_engine_the_monodromy_is_the_discrete_map_and_tends_to_exp_lambda_t(scheme):
    """Linear supports, no rub (no links): the tangent over a forcing period is the scheme's
    amplification matrix to that power to 1e-8; its least-damped multipliers approach
    exp(lambda T) of the continuous eigenvalues as the step shrinks (second order: the error
    at 512 steps per revolution is under a third of that at 256). For the default scheme and
    for HHT-alpha, which the step loop runs from its constants alone (solver/schemes.py)."""
    from rotorstudy.solver.linearised import linearised_links, state_matrix

    errors = []
    for steps in (256, 512):
        system = _system("linear", False, 12000.0, reduced=True, steps=steps, scheme=scheme)
        n, N = system.n, forcing_period_steps(system)
        eye = np.eye(3 * n)
        mono = _compiled(system, start_state(system), eye, N).T  # column j: the image of e_j
        G = np.linalg.matrix_power(_amplification_matrix(system), N)
        assert np.abs(mono - G).max() <= 1e-8 * np.abs(G).max()
        lam = np.linalg.eigvals(state_matrix(system, linearised_links(system)))
        T = N * system.dt
        slow = lam[np.argsort(-lam.real)][:6]  # the least damped
        mu = np.linalg.eigvals(mono)
        errors.append(max(np.min(np.abs(mu - np.exp(l * T))) / abs(np.exp(l * T)) for l in slow))
    assert errors[1] < errors[0] / 3, errors
    assert errors[1] < 1e-2, errors


def test_the_lyapunov_exponent_of_a_linear_engine_is_its_slowest_decay_rate():
    """On a linear engine (linear supports, no rub) every tangent vector decays as the least
    damped mode does: the largest Lyapunov exponent by the exact tangent is that mode's
    ``Re(lambda)`` (negative), window after window once the faster modes have died out.

    The next mode decays at -12.5 1/s against the slowest's -11.4, so its share of the tangent
    falls by only e^-1 a second: after 400 revolutions (2 s) the 50-revolution windows were still
    3 % off (-11.77 against -11.42 on an Intel Xeon, which failed a 3 % bound the AMD EPYC passed);
    after 800 the last three are within 0.2 % (the bound is 1.5 %)."""
    from rotorstudy.solver.linearised import linearised_links, state_matrix
    from rotorstudy.solver.lyapunov import largest_lyapunov_exponent

    system = _system("linear", False, 12000.0, reduced=True)
    lam = np.linalg.eigvals(state_matrix(system, linearised_links(system)))
    slowest = float(np.max(lam.real))
    est = largest_lyapunov_exponent(system, start_state(system), revolutions=800, windows=16)
    assert slowest < 0
    np.testing.assert_allclose(est.window_exponents[-3:], slowest, rtol=0.015)
    # converging on it: the early windows, where the faster modes are still there, decay faster
    assert est.window_exponents[0] < slowest * 1.2
    assert not est.positive()


def test_shooting_by_the_tangent_finds_the_orbit_and_multipliers_of_the_differences():
    """Shooting and the Floquet multipliers with the monodromy products by the exact tangent
    (``ShootingOptions(monodromy="tangent")``) find the orbit that the directional differences
    find, and the same largest multipliers (linear supports + rub, reduced model)."""
    from rotorstudy.orbits import ShootingOptions, shoot
    from rotorstudy.solver.engine_orbits import engine_problem

    system = _system("linear", True, 20100.0, reduced=True)
    state = start_state(system)
    advance(system, state, 20000)
    problem = engine_problem(system.case, state.angles)
    x0 = np.concatenate([state.q, state.v])
    found = {how: shoot(problem, 20100.0, x0, ShootingOptions(monodromy=how, multipliers=4))
             for how in ("differences", "tangent")}
    (o_fd, mu_fd), (o_t, mu_t) = found["differences"], found["tangent"]
    assert o_fd.converged and o_t.converged
    assert np.abs(o_t.x - o_fd.x).max() <= 1e-6 * np.abs(o_fd.x).max()
    np.testing.assert_allclose(np.abs(mu_t), np.abs(mu_fd), rtol=1e-4)


@pytest.mark.parametrize("reduced", [False, True], ids=["full", "reduced"])
def test_the_tangent_replayed_along_a_kept_run_is_the_tangent_carried_with_it(reduced):
    """The nonlinear supports with the rub: vectors replayed along a run that kept its link
    trajectory (``advance(keep_links=True)``, ``replay_tangent``) are the vectors carried along
    that run, to rounding, the first time (which linearises every step) and again from the kept
    linearisations; the run itself is unchanged by keeping its trajectory."""
    from rotorstudy.solver.stepping import replay_tangent

    system = _system("nonlinear", True, 21000.0, reduced)
    state = start_state(system)
    advance(system, state, 2000)
    n = system.n
    dx = _vectors(n, k=3, seed=2)
    carried = _compiled(system, state, dx, 300)
    plain, kept = state.copy(), state.copy()
    advance(system, plain, 300, newton_tol=1e-13)
    run = advance(system, kept, 300, newton_tol=1e-13, keep_links=True)
    assert np.array_equal(plain.q, kept.q) and run.links.rows.shape == (300, 3 * system.step_arrays["dof_a"].shape[0])
    for attempt in range(2):
        dq, dv, da = dx[:, :n].copy(), dx[:, n:2 * n].copy(), dx[:, 2 * n:].copy()
        replay_tangent(system, run.links, (dq, dv, da))
        got = np.hstack([dq, dv, da])
        assert np.abs(got - carried).max() <= 1e-12 * np.abs(carried).max(), attempt
        assert run.links.tape is not None and bool(run.links.tape.filled[0])


def test_the_engine_problem_replays_its_tangent_along_its_last_flow():
    """The engine problem's tangent at the point of its last flow (the products of one Newton
    update) equals the flow's tangent carried along a fresh run (engine_flow_jvp), and at
    another point it runs that point's flow first (reduced model, nonlinear supports); a point
    whose run diverges flows to NaN."""
    from rotorstudy.solver.engine_orbits import EngineOrbits

    system = _system("nonlinear", False, 9000.0, reduced=True, steps=64)
    state = start_state(system)
    advance(system, state, 30 * 64)
    angles = state.angles.copy()
    orbits = EngineOrbits(system.case, angles)
    x = np.concatenate([state.q, state.v])
    V = _vectors(system.n, k=2, seed=3)[:, :2 * system.n]
    phi_ref, jv_ref = engine_flow_jvp(orbits.system(9000.0), angles)(x, V)
    phi = orbits.flow(x, 9000.0)
    np.testing.assert_allclose(phi, phi_ref, rtol=0, atol=1e-14 * np.abs(phi_ref).max())
    for point in (x, phi):  # the last flow's point, then another
        want = engine_flow_jvp(orbits.system(9000.0), angles)(point, V)
        got = orbits.tangent(point, V, 9000.0)
        assert np.abs(got[1] - want[1]).max() <= 1e-10 * np.abs(want[1]).max()
        assert np.abs(got[0] - want[0]).max() <= 1e-14 * np.abs(want[0]).max()
    # a trial point outside the physics (every displacement 1e4 times the settled one: the SFD
    # rings through their clearance) gives NaN, which shooting takes as a worse residual
    assert np.isnan(orbits.flow(1e4 * x, 9000.0)).all()


def test_a_replayed_steps_link_response_is_the_inverse_of_its_twin():
    """The replay's link phase (module docstring of solver/tangent.py): the compiled response
    matrix ``(I + W S)^-1`` (Gauss-Jordan with pivoting) equals NumPy's inverse, also where
    pivoting is needed (a zero diagonal), and its product gives the carried step's ``dg1`` from
    the substitution ``dr1 = (I + S W)^-1 (dr_lin - S D1 (drd_hat - cv dr_hat))``."""
    from rotorstudy.solver.tangent import _invert, _response_matrix

    rng = np.random.default_rng(7)
    a = rng.standard_normal((6, 6))
    a[0, 0] = 0.0  # the first pivot must come from another row
    got = a.copy()
    _invert(got, np.zeros(6, dtype=np.int64), np.empty(6))
    np.testing.assert_allclose(got, np.linalg.inv(a), rtol=0, atol=1e-12 * np.abs(np.linalg.inv(a)).max())

    nl, cv = 4, 3.0e3
    X = rng.standard_normal((2 * nl, 2 * nl))
    S = 1e-8 * (X @ X.T + np.eye(2 * nl))  # a compliance: symmetric positive definite, m/N
    kmat = 1e8 * rng.standard_normal((nl, 2, 2))
    dmat = 1e4 * np.abs(rng.standard_normal((nl, 2, 2)))
    W, D = np.zeros((2 * nl, 2 * nl)), np.zeros((2 * nl, 2 * nl))
    for l in range(nl):
        W[2 * l:2 * l + 2, 2 * l:2 * l + 2] = kmat[l] + cv * dmat[l]
        D[2 * l:2 * l + 2, 2 * l:2 * l + 2] = dmat[l]
    G = np.empty((2 * nl, 2 * nl))
    _response_matrix(S, kmat, dmat, cv, G, np.zeros(2 * nl, dtype=np.int64), np.empty(2 * nl))
    want = np.linalg.inv(np.eye(2 * nl) + W @ S)
    np.testing.assert_allclose(G, want, rtol=0, atol=1e-12 * np.abs(want).max())
    r_lin, r_hat, rd_hat = (rng.standard_normal(2 * nl) for _ in range(3))
    dr1 = np.linalg.solve(np.eye(2 * nl) + S @ W, r_lin - S @ D @ (rd_hat - cv * r_hat))
    dg_carried = -(W - cv * D) @ dr1 - D @ (rd_hat + cv * (dr1 - r_hat))
    dg_replayed = -G @ (W @ r_lin + D @ (rd_hat - cv * r_hat))
    np.testing.assert_allclose(dg_replayed, dg_carried, rtol=0, atol=1e-10 * np.abs(dg_carried).max())
