"""The link solve's starting point, the extrapolated Newton step (:mod:`rotorstudy.solver.link_solve`):
the kernel against its readable twin, and what it is for, measured on the paper's engine: a start
an order of magnitude closer to the step's solution than the linear response to the extrapolated
forces, so that most steps converge after one update with one evaluation. And the step's link
predictors, which take the last step's link loads from the same link equation
(:func:`~rotorstudy.solver.linear_step.link_predictors_after_solve`), against the product with ``S``."""
import numpy as np
import pytest

from rotorstudy.forces.links import link_forces, link_phases
from rotorstudy.solver import advance, build_system, case_from_dict, start_state
from rotorstudy.solver.linear_step import link_predictors, link_predictors_after_solve
from rotorstudy.solver.link_solve import (_newton_matrix, extrapolated_newton_predictor,
                                          extrapolated_newton_predictor_reference, predictor_history)
from rotorstudy.solver.stepping import run_inputs

from conftest import ENGINE

PAPER = dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(sfds=["sfd2", "sfd3", "sfd4", "sfd6"]),
             unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14],
             reduction=dict(max_frequency=10000.0))


def _tangent_matrix(kmat, dmat, cv):
    """``W = blockdiag(kmat + cv dmat)``, (2L, 2L)."""
    nl = kmat.shape[0]
    W = np.zeros((2 * nl, 2 * nl))
    for l in range(nl):
        W[2 * l:2 * l + 2, 2 * l:2 * l + 2] = kmat[l] + cv * dmat[l]
    return W


@pytest.mark.parametrize("have_jac", [True, False])
def test_extrapolated_newton_predictor_matches_its_twin(have_jac):
    """The kernel's form (the second difference of the linear responses) against the twin's (the
    forces extrapolated and linearised), for past steps that satisfy their own link equations
    ``r_k = r_lin_k + S g_k``; and the predictor's history at a run's start."""
    rng = np.random.default_rng(7)
    nl, cv = 11, 3.7e4
    m2 = 2 * nl
    S = rng.normal(size=(m2, m2)) * 1e-9
    kmat, dmat = rng.normal(size=(nl, 2, 2)) * 1e8, rng.normal(size=(nl, 2, 2)) * 1e3
    r, r_prev, r_lin = (rng.normal(size=m2) * 1e-5 for _ in range(3))
    g, g_prev = rng.normal(size=m2) * 1e3, rng.normal(size=m2) * 1e3
    lin_hist = np.stack([r - S @ g, r_prev - S @ g_prev])
    jac, piv = np.empty((m2, m2)), np.zeros(m2, dtype=np.int64)
    _newton_matrix(S, kmat, dmat, cv, jac, piv, np.empty(m2))
    inputs = [x.copy() for x in (r, r_prev, r_lin, lin_hist)]
    out = np.empty(m2)
    extrapolated_newton_predictor(r, r_prev, r_lin, lin_hist, jac, piv, have_jac, out)
    W = _tangent_matrix(kmat, dmat, cv) if have_jac else None
    ref = extrapolated_newton_predictor_reference(r, r_prev, g, g_prev, r_lin, S, W)
    np.testing.assert_allclose(out, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    for before, after in zip(inputs, (r, r_prev, r_lin, lin_hist)):
        np.testing.assert_array_equal(before, after)  # the inputs left as they are
    if have_jac:  # the step's equation, linearised about the extrapolation, holds at the predictor
        r_ext, g_ext = 2 * r - r_prev, 2 * g - g_prev
        lhs = out - r_lin - S @ (g_ext - W @ (out - r_ext))
        assert np.abs(lhs).max() < 1e-9 * np.abs(out).max()
    start = np.empty((2, m2))
    predictor_history(r, g, S, start)
    np.testing.assert_allclose(start, np.stack([r - S @ g] * 2), rtol=1e-12, atol=1e-20)
    extrapolated_newton_predictor(r, r, r_lin, start, jac, piv, False, out)  # from rest: r_lin + S g
    np.testing.assert_allclose(out, r_lin + S @ g, rtol=1e-9, atol=1e-9 * np.abs(out).max())


@pytest.mark.parametrize("fused", [True, False])
def test_link_predictors_after_a_solve_take_s_g0_from_its_link_equation(fused):
    """On the reduced paper engine's link table: ``r_lin`` from the last step's solution and linear
    response, ``B^T q_lin + c_g (r0 - r_lin0)``, against ``B^T q_lin + S c_g g0``: they differ by
    exactly ``c_g`` times the residual the last step left, ``r0 - r_lin0 - S g0``; the Newmark
    predictors, and the sparse form (whose link loads are in its right-hand side), to the bit."""
    s = build_system(case_from_dict(PAPER), 8400.0)
    _, _, links = run_inputs(s, start_state(s).angles)
    rng = np.random.default_rng(11)
    m2, c_g = links.S.shape[0], s.step_arrays["scheme"].af * s.step_arrays["scheme"].inv1f
    q_lin, q_hat, v_hat = (rng.normal(size=s.n) * 1e-5 for _ in range(3))
    g0, lin_hist = rng.normal(size=m2) * 1e3, rng.normal(size=(2, m2)) * 1e-5
    left = rng.normal(size=m2) * 1e-11  # the last step's link residual, of the Newton tolerance's order
    r0 = lin_hist[0] + links.S @ g0 + left
    exact, settled = ([np.empty(m2) for _ in range(3)] for _ in range(2))
    link_predictors(links, fused, q_lin, q_hat, v_hat, c_g * g0, *exact)
    link_predictors_after_solve(links, fused, q_lin, q_hat, v_hat, c_g, r0, lin_hist, *settled)
    np.testing.assert_array_equal(settled[1], exact[1])
    np.testing.assert_array_equal(settled[2], exact[2])
    if fused:
        np.testing.assert_allclose(settled[0] - exact[0], c_g * left, rtol=1e-4, atol=1e-19)
    else:
        np.testing.assert_array_equal(settled[0], exact[0])


@pytest.fixture(scope="module")
def settled_links():
    """Reduced paper engine, nonlinear supports, 8400 rpm: 400 steps' converged link
    coordinates, their forces and tangents, and the linear responses, after 23000 steps; and
    the Newton work per step of the kernel over 5000 steps there."""
    s = build_system(case_from_dict(PAPER), 8400.0)
    st = start_state(s)
    advance(s, st, 23000)
    work = {k: v / 5000 for k, v in advance(s, st, 5000).work.items()}
    angles = np.asarray(st.angles, float).copy()
    n = 400
    rows = advance(s, st, n, keep_links=True).links.rows
    sa = s.step_arrays
    S, cv, dt = sa["S"], sa["scheme"].cv, sa["scheme"].dt
    _, _, links = run_inputs(s, angles)
    m2, nl = S.shape[0], links.kinds.shape[0]
    R, RH, RDH = rows[:, :m2], rows[:, m2:2 * m2], rows[:, 2 * m2:]
    G, W = np.zeros((n, m2)), np.zeros((n, m2, m2))
    phase, kmat, dmat = np.zeros((nl, 2)), np.zeros((nl, 2, 2)), np.zeros((nl, 2, 2))
    for k in range(n):
        link_phases((k + 1) * dt, links.kinds, links.params, links.omegas, links.angle0, phase)
        link_forces(R[k], RDH[k] + cv * (R[k] - RH[k]), phase, links.kinds, links.params, links.omegas, links.dirs,
                    G[k], kmat, dmat)
        W[k] = _tangent_matrix(kmat, dmat, cv)
    return dict(S=S, R=R, G=G, W=W, r_lin=R - G @ S.T, work=work)


def test_the_extrapolated_newton_step_starts_ten_times_closer(settled_links):
    """Against the converged link coordinates of each step: the extrapolated Newton step with
    the last step's tangent is a median ten times closer than the linear response to the
    extrapolated forces (measured: 1.8e-10 against 2.2e-9 m), and below the Newton tolerance's
    reach of one update (9e-10 m: ``theta/(1-theta) |delta| < 1e-10`` with ``theta`` >= 0.1) in
    most steps, where the linear response is in few."""
    d = settled_links
    S, R, G, W, r_lin = d["S"], d["R"], d["G"], d["W"], d["r_lin"]
    newton, forced = [], []
    for k in range(2, R.shape[0]):
        args = (R[k - 1], R[k - 2], G[k - 1], G[k - 2], r_lin[k], S)
        newton.append(np.abs(extrapolated_newton_predictor_reference(*args, W[k - 1]) - R[k]).max())
        forced.append(np.abs(extrapolated_newton_predictor_reference(*args) - R[k]).max())
    newton, forced = np.array(newton), np.array(forced)
    assert np.median(newton) < 0.2 * np.median(forced)
    assert np.mean(newton < 9e-10) > 0.7
    assert np.mean(forced < 9e-10) < 0.3


def test_the_kernel_solves_most_steps_with_one_evaluation(settled_links):
    """The kernel's Newton work at that point (with its kept, older Newton matrix): 1.38 link
    evaluations, 1.28 updates and 0.16 factorizations a step (c6870ba; 1.40, 1.29 and 0.16 before
    the link predictors took S g0 from the link equation, 8a759b6), against 2.20, 1.95 and 0.42 from the
    linear response (e0e303b, AMD EPYC); the bounds leave room for another CPU's rounding."""
    work = settled_links["work"]
    assert work["link_evaluations"] < 1.6
    assert work["newton_updates"] < 1.5
    assert work["factorizations"] < 0.25
