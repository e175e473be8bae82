"""Implicit generalized-alpha integrator with Newton on the link coordinates only.

The model is ``M a + Ct v + K q = f(t) + B g(B^T q, B^T v, t)`` with
``Ct = C + sum_s Omega_s G_s`` and ``g`` the forces of the nonlinear links
(bearings, SFDs, rubs) in their relative coordinates ``r = B^T q``.

The generalized-alpha method (Chung and Hulbert 1993) enforces the equation
of motion at the intermediate instants ``n+1-alpha_m`` (inertia) and
``n+1-alpha_f`` (all other forces, link forces interpolated as
``(1-alpha_f) g1 + alpha_f g0``) with the Newmark relations

    q1 = q0 + dt v0 + dt^2 ((1/2 - beta) a0 + beta a1),
    v1 = v0 + dt ((1 - gamma) a0 + gamma a1).

It is second order and unconditionally stable, and its spectral radius at
infinite frequency ``rho_inf`` damps the contact and housing modes far
above the response (``omega dt >> 1``) that the trapezoidal rule
(``rho_inf = 1``, energy-conserving for linear systems) would leave ringing
from step to step. One step reduces to

    A q1 = rhs(q0, v0, a0, g0, t0, t1) + B g1,
    A = K + gamma/(beta dt) Ct + (1-alpha_m)/((1-alpha_f) beta dt^2) M,

so ``q1 = q_lin + P g1`` with ``q_lin = A^-1 rhs`` (one sparse product of
``M`` and ``Ct`` on their common pattern, :func:`history_operator`, and
small dense products with the pre-computed inverses of the diagonal blocks
of ``A``, :func:`block_order`) and ``P = A^-1 B``. Only the ``2 L`` link
coordinates are unknown: ``r1 = B^T q_lin + S g(r1, rd1, t1)`` with
``S = B^T P`` and ``rd1`` affine in ``r1``; a Newton iteration with line
search solves that small system (:mod:`.link_solve`: the predictor, when the Newton
matrix is refactored, the stopping test). Accuracy alone sets ``dt``.

A step reads predict -> linear response -> link solve -> update -> guard
(:func:`generalized_alpha_run`); the linear response has two forms, sparse and
fused, that give the same step (:mod:`.linear_step`). The run's inputs are
named tuples: :class:`LinearStructure`, :class:`Loads`, :class:`LinkTable`,
:class:`Recording` and the Newton solve's :class:`NewtonOptions`.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from ..forces.links import link_forces, link_phases
from .linear_step import (_BLAS_BLOCK, _block_solve, _block_solve_blas, _effective_product,
                          link_predictors_after_solve, linear_response_fused, linear_rhs, update_state)
from .link_solve import (BOUND_EXCEEDED, CHECK_EVERY, NEWTON_FAILED, NONFINITE, OK, SFD_CONTACT, NewtonOptions,
                         _gather, link_solve, newton_work, predictor_history)
from .tangent import tangent_start, tangent_step, tangent_work

__all__ = ["BOUND_EXCEEDED", "NEWTON_FAILED", "NONFINITE", "OK", "SFD_CONTACT", "LinearStructure", "LinkTable", "Loads",
           "NewtonOptions", "Recording", "generalized_alpha_run"]

#: the linear structure in block order (:func:`~.linear_step.block_order`): ``M / (1 - alpha_f)``,
#: ``Ct / (1 - alpha_f)`` and ``A`` on one sparse pattern (``h_ptr, h_idx, h_val, a_val``,
#: :func:`~.linear_step.history_operator`); the inverse of ``A`` by its diagonal blocks
#: (``blk_start, blk_inv``); for the fused form (:func:`~.linear_step.use_fused_history`; empty
#: otherwise) the blocks of :func:`~.linear_step.fused_history_operator` and ``A^-1 f_const / (1 - alpha_f)``
LinearStructure = namedtuple("LinearStructure", ["h_ptr", "h_idx", "h_val", "a_val", "blk_start", "blk_inv", "blk_hist",
                                                 "q_force"])

#: the constant load (gravity, N) and the harmonic loads ``amp (cos, sin)(omega t + phase)`` on the
#: ``(x, y)`` DOFs ``exc_dofs[e]`` (unbalances; ``phase`` includes the spool angle at ``t = 0``)
#: with, for the fused form, their :func:`~.linear_step.harmonic_columns`
Loads = namedtuple("Loads", ["f_const", "exc_dofs", "exc_amp", "exc_omega", "exc_phase", "exc_cols"])

#: the links: the DOFs of the first and second body of each link coordinate (-1: ground);
#: ``PT = (A^-1 B)^T`` (2L, n) and the ranges of its nonzeros (:func:`~.linear_step.column_ranges`);
#: ``S = B^T A^-1 B``; the link table and spool kinematics (:mod:`rotorstudy.forces.links`: spool
#: ``s`` turns at ``omegas[s]`` rad/s from ``angle0[s]`` rad at ``t = 0``); the largest allowed
#: ``|r|`` per link coordinate, m (a divergence guard); the largest SFD eccentricity ratio a run may
#: reach (``integration.sfd_eps_limit``: the step that reaches it stops the run)
LinkTable = namedtuple("LinkTable", ["dof_a", "dof_b", "PT", "p_ranges", "S", "kinds", "params", "omegas", "angle0",
                                     "dirs", "bound", "eps_limit"])

#: DOFs recorded every ``every`` steps (0: none) into ``q`` and ``v``, and the largest SFD
#: eccentricity ratio each recorded step's link solve evaluated into ``eps``; ``links``: every
#: step's converged link coordinates and their predictors ``(r, r_hat, rd_hat)`` (steps, 3 x 2L),
#: what the tangent of the step needs (:func:`~.tangent.tangent_replay`), or no rows: none kept
Recording = namedtuple("Recording", ["dofs", "every", "q", "v", "eps", "links"])

@njit(cache=True, _nrt=False)
def _guard(r, bound):
    """``BOUND_EXCEEDED`` (or ``NONFINITE``) if a link coordinate left its bound, else ``OK``."""
    for i in range(r.shape[0]):
        if not abs(r[i]) <= bound[i]:
            return BOUND_EXCEEDED if np.isfinite(r[i]) else NONFINITE
    return OK


@njit(cache=True, _nrt=False)
def _record(record, n_rec, q, v, eps):
    """Keep the recorded DOFs of this step in row ``n_rec``; returns the rows filled."""
    if n_rec >= record.q.shape[0]:
        return n_rec
    for k in range(record.dofs.shape[0]):
        record.q[n_rec, k] = q[record.dofs[k]]
        record.v[n_rec, k] = v[record.dofs[k]]
    record.eps[n_rec] = eps
    return n_rec + 1


@njit(cache=True, _nrt=False)
def _keep_links(trajectory, step, r, r_hat, rd_hat):
    """Row ``step`` of ``trajectory``: ``(r, r_hat, rd_hat)`` of the step just taken."""
    m2 = r.shape[0]
    for i in range(m2):
        trajectory[step, i] = r[i]
        trajectory[step, m2 + i] = r_hat[i]
        trajectory[step, 2 * m2 + i] = rd_hat[i]


@njit(cache=True)
def generalized_alpha_run(q, v, a, t0, sc, n_steps, linear, loads, links, record, newton, tangent, linear0, loads0):
    """Advance ``n_steps`` steps from ``(q, v, a)`` at ``t0`` (m, m/s, m/s^2), in place.

    ``sc``: the scheme's constants for its time step (:class:`~.schemes.Scheme`, a scheme of the
    generalized-alpha family, :mod:`.schemes`); ``linear``, ``loads``, ``links``, ``record``, ``newton``: a
    :class:`LinearStructure`, :class:`Loads`, :class:`LinkTable`, :class:`Recording` and
    :class:`NewtonOptions`; ``tangent`` a :class:`~.tangent.Tangent` whose vectors are advanced
    with the state, in place (its exact tangent, :mod:`.tangent`; none: ``no_tangent``), and
    ``linear0``, ``loads0`` the structure and loads without loads that they see
    (:func:`~.tangent.zero_loads`). Each
    step: predict, the linear response ``q_lin`` (sparse or fused form, :mod:`.linear_step`), the
    Newton solve of the link coordinates (:func:`~.link_solve.link_solve`), the state update, the
    divergence guard, the record, the tangent.
    The work arrays are allocated here and handed to the phases as arrays, and the phases run
    without Numba's runtime: in this function, which has it (allocation, the BLAS block solve),
    a named tuple's array read or an array passed to a function with the runtime costs
    reference counts at every step (4-9 % of a step, measured).

    Returns
    -------
    (status, steps, newton_updates, eps_peak, link_evaluations, factorizations)
        ``OK`` or the reason of the stop; the steps completed; the Newton updates (solves with
        the Newton matrix), the largest SFD eccentricity ratio met, the evaluations of all link
        forces and the LU factorizations of the Newton matrix, over all steps.
    """
    dt = sc.dt
    fused = linear.blk_hist.shape[0] > 0
    blk_start, blk_inv, bound = linear.blk_start, linear.blk_inv, links.bound
    kinds, params, omegas, angle0, eps_limit = links.kinds, links.params, links.omegas, links.angle0, links.eps_limit
    big_blocks = blk_inv.shape[1] > _BLAS_BLOCK
    am, af, gamma, beta, cq, cv, cm = sc.am, sc.af, sc.gamma, sc.beta, sc.cq, sc.cv, sc.cm
    n, m2, nl = q.shape[0], links.dof_a.shape[0], links.kinds.shape[0]
    q_hat, v_hat, aq, rhs, q_lin = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    uw, uw_rows = np.empty((n, 2)), np.empty((2, n))
    xb, yb = np.zeros(blk_inv.shape[1]), np.zeros(blk_inv.shape[1])
    r, rd, r_hat, rd_hat, r_lin = np.empty(m2), np.empty(m2), np.empty(m2), np.empty(m2), np.empty(m2)
    g, g_scaled, r_prev, lin_hist = np.zeros(m2), np.empty(m2), np.empty(m2), np.empty((2, m2))
    nw = newton_work(m2, nl)
    # the Newton matrix is not factored yet, the contraction 0.5 until measured, measured long ago
    memory = np.array([0.0, 0.5, float(CHECK_EVERY)])
    phase = np.zeros((nl, 2))
    n_tan = tangent.dq.shape[0]
    tw, jw = tangent_work(n if n_tan > 0 else 0, m2 if n_tan > 0 else 0, nl if n_tan > 0 else 0)
    n_rec = 0
    newton_total = 0
    evaluations = 0
    factorizations = 0

    _gather(q, links.dof_a, links.dof_b, r)
    _gather(v, links.dof_a, links.dof_b, rd)
    link_phases(t0, links.kinds, links.params, links.omegas, links.angle0, phase)
    eps_peak = link_forces(r, rd, phase, links.kinds, links.params, links.omegas, links.dirs, g, nw.kmat, nw.dmat)
    if eps_peak >= eps_limit:
        return SFD_CONTACT, 0, 0, eps_peak, 0, 0
    r_prev[:] = r  # the Newton predictor's history: the first step extrapolates from rest
    predictor_history(r, g, links.S, lin_hist)
    if not fused:
        _effective_product(linear.h_ptr, linear.h_idx, linear.a_val, q, aq)
    if n_tan > 0:
        tangent_start(tangent, linear, links, fused, r, rd, phase, tw, jw)

    for step in range(n_steps):
        t_0 = t0 + step * dt
        t1 = t_0 + dt
        # predict: the Newmark predictors and the history weights u, w (inline: here the
        # compiler knows that the arrays allocated above alias nothing and vectorizes the loop;
        # as a function of its own it cost 3 % of a step, measured)
        for i in range(n):
            qh = q[i] + dt * v[i] + dt * dt * (0.5 - beta) * a[i]
            vh = v[i] + dt * (1.0 - gamma) * a[i]
            q_hat[i] = qh
            v_hat[i] = vh
            u = (1.0 - am) * cq * qh - am * a[i] + af * cm * q[i]
            w = (1.0 - af) * (cv * qh - vh) - af * v[i] + af * cv * q[i]
            if fused:
                uw_rows[0, i] = u
                uw_rows[1, i] = w
            else:
                uw[i, 0] = u
                uw[i, 1] = w
        if fused:
            linear_response_fused(linear, loads, sc.af, sc.inv1f, t_0, t1, q, uw_rows, g, g_scaled, q_lin)
        else:
            linear_rhs(linear, loads, links, sc.af, sc.inv1f, t_0, t1, uw, aq, g, rhs)
            if big_blocks:  # BLAS (Numba's runtime), called only where it pays
                _block_solve_blas(blk_start, blk_inv, rhs, q_lin, xb, yb)
            else:
                _block_solve(blk_start, blk_inv, rhs, q_lin)
        link_predictors_after_solve(links, fused, q_lin, q_hat, v_hat, sc.af * sc.inv1f, r, lin_hist, r_lin, r_hat,
                                    rd_hat)
        link_phases(t1, kinds, params, omegas, angle0, phase)
        status, updates, evals, facts, eps = link_solve(r, r_prev, r_lin, lin_hist, r_hat, rd_hat, sc.cv, links, g,
                                                        phase, newton, nw, memory)
        newton_total += updates
        evaluations += evals
        factorizations += facts
        eps_peak = max(eps_peak, eps)
        if status != OK:
            return status, step, newton_total, eps_peak, evaluations, factorizations
        update_state(q, v, a, sc, fused, links, g, g_scaled, q_lin, q_hat, v_hat, aq, rhs)
        status = SFD_CONTACT if eps >= eps_limit else _guard(r, bound)
        if status != OK:  # stopped at the step where it happened
            return status, step + 1, newton_total, eps_peak, evaluations, factorizations
        if record.every > 0 and (step + 1) % record.every == 0:
            n_rec = _record(record, n_rec, q, v, eps)
        if record.links.shape[0] > 0:
            _keep_links(record.links, step, r, r_hat, rd_hat)
        if n_tan > 0:
            tangent_step(tangent, sc, fused, linear0, loads0, links, t_0, t1, r, r_hat, rd_hat, phase, tw, jw)
    return OK, n_steps, newton_total, eps_peak, evaluations, factorizations
