"""The exact tangent of a generalized-alpha step: the derivative of the step map with respect to
its starting state, carried along a run (:func:`~.generalized_alpha.generalized_alpha_run`).

A step maps ``(q0, v0, a0, g0)`` to ``(q1, v1, a1, g1)`` (:mod:`.generalized_alpha`: ``g`` is the
link forces, which the scheme carries). All of it is linear but the link equations
``r1 = r_lin + S g(r1, rd1)``, ``rd1 = rd_hat + cv (r1 - r_hat)``. Their converged solution is a
smooth function of the state wherever the forces are (implicit function theorem), with

    (I + S (K1 + cv D1)) dr1 = dr_lin - S D1 (drd_hat - cv dr_hat),
    dg1 = -K1 dr1 - D1 (drd_hat + cv (dr1 - dr_hat)),

``K1 = -dg/dr`` and ``D1 = -dg/drd`` at the converged ``(r1, rd1)`` (every link's complete
Jacobian, :func:`~rotorstudy.forces.links.link_jacobians`: the SFD films' position stiffness,
which the Newton matrix omits, included). The linear rest of the step is the step itself
without its loads: the tangent runs the same kernels (:mod:`.linear_step`, the predictors and
the update of :mod:`.generalized_alpha`) on the tangent vectors with zero gravity, zero
unbalance and zero link loads of their own. So the tangent is that of the exact solution of each
step's equations, not of the Newton iterates, and needs no difference step: propagated over a
forcing period it gives monodromy-matrix products to rounding (:mod:`.engine_orbits`).

Eliminating ``dr1`` (``W = K1 + cv D1``; ``W (I + S W)^-1 = (I + W S)^-1 W``) gives the same
``dg1`` as one product, ``dg1 = -(I + W S)^-1 (W dr_lin + D1 (drd_hat - cv dr_hat))``: the run
carrying its vectors factors ``I + S W`` (the Newton matrix's builder) and solves, once a step;
a replay (:func:`tangent_replay`) keeps the step's response matrix ``(I + W S)^-1`` itself, so
that each later vector's link phase is a matrix-vector product instead of a substitution.

Its readable twin is :func:`~.tangent_reference.step_tangent_reference` (dense NumPy, one step at a time).
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from ..forces.links import link_jacobians, link_phases
from .linear_step import _block_solve, _effective_product, link_predictors, linear_response_fused, linear_rhs, update_state
from .link_solve import _gather, _lu_solve, _newton_matrix, newton_work

#: the tangent vectors a run carries, one per row: displacement, velocity, acceleration (k, n),
#: link forces (k, 2L) and, for the sparse form, ``A dq`` (k, n); ``k = 0``: none
Tangent = namedtuple("Tangent", ["dq", "dv", "da", "dg", "aq"])

#: the tangent phase's work arrays (one vector at a time)
TangentWork = namedtuple("TangentWork", ["q_hat", "v_hat", "uw", "uw_rows", "rhs", "q_lin", "r_lin", "r_hat",
                                         "rd_hat", "g_scaled", "dr", "drd"])


def no_tangent(n: int, m2: int) -> Tangent:
    """A :class:`Tangent` with no vectors (a run without tangent)."""
    return Tangent(np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, m2)), np.zeros((0, n)))


@njit(cache=True)
def tangent_work(n, m2, nl):
    """A :class:`TangentWork` and the :class:`~.link_solve.NewtonWork` of the tangent's link
    Jacobians and matrix."""
    tw = TangentWork(np.empty(n), np.empty(n), np.empty((n, 2)), np.empty((2, n)), np.empty(n), np.empty(n),
                     np.empty(m2), np.empty(m2), np.empty(m2), np.empty(m2), np.empty(m2), np.empty(m2))
    return tw, newton_work(m2, nl)


@njit(cache=True, _nrt=False)
def _force_tangent(kmat, dmat, dr, drd, dg):
    """``dg = -(K dr + D drd)``, link by link (``kmat``, ``dmat``: (L, 2, 2))."""
    for l in range(kmat.shape[0]):
        k = kmat[l]
        d = dmat[l]
        for i in range(2):
            dg[2 * l + i] = -(k[i, 0] * dr[2 * l] + k[i, 1] * dr[2 * l + 1] + d[i, 0] * drd[2 * l]
                              + d[i, 1] * drd[2 * l + 1])


@njit(cache=True, _nrt=False)
def tangent_start(tangent, linear, links, fused, r, rd, phase, tw, jw):
    """The tangents of the run's first link forces ``g0 = g(r0, rd0, t0)`` (``phase`` at ``t0``)
    and, for the sparse form, ``A dq0``."""
    link_jacobians(r, rd, phase, links.kinds, links.params, links.omegas, links.dirs, jw.res, jw.kmat, jw.dmat)
    for j in range(tangent.dq.shape[0]):
        _gather(tangent.dq[j], links.dof_a, links.dof_b, tw.dr)
        _gather(tangent.dv[j], links.dof_a, links.dof_b, tw.drd)
        _force_tangent(jw.kmat, jw.dmat, tw.dr, tw.drd, tangent.dg[j])
        if not fused:
            _effective_product(linear.h_ptr, linear.h_idx, linear.a_val, tangent.dq[j], tangent.aq[j])


@njit(cache=True, _nrt=False)
def _predict(q, v, a, dt, am, af, gamma, beta, cq, cv, cm, fused, q_hat, v_hat, uw, uw_rows):
    """The Newmark predictors and history weights of one state (the run's inline predictor,
    which stays inline there for speed: :func:`~.generalized_alpha.generalized_alpha_run`)."""
    for i in range(q.shape[0]):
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


@njit(cache=True, _nrt=False)
def _link_tangent(links, cv, jw, tw, dg):
    """``dr1`` and ``dg1`` of one vector (module docstring) from its ``dr_lin``, ``dr_hat``,
    ``drd_hat`` (in ``tw``) with the factored matrix and the Jacobians in ``jw``."""
    S = links.S
    m2 = S.shape[0]
    b = jw.res
    for l in range(m2 // 2):  # D1 (drd_hat - cv dr_hat), per link
        d = jw.dmat[l]
        for i in range(2):
            jw.delta[2 * l + i] = (d[i, 0] * (tw.rd_hat[2 * l] - cv * tw.r_hat[2 * l])
                                   + d[i, 1] * (tw.rd_hat[2 * l + 1] - cv * tw.r_hat[2 * l + 1]))
    for i in range(m2):
        acc = tw.r_lin[i]
        s_row = S[i]
        for c in range(m2):
            acc -= s_row[c] * jw.delta[c]
        b[i] = acc
    _lu_solve(jw.jac, jw.piv, b)
    for i in range(m2):
        tw.drd[i] = tw.rd_hat[i] + cv * (b[i] - tw.r_hat[i])
    _force_tangent(jw.kmat, jw.dmat, b, tw.drd, dg)


@njit(cache=True, _nrt=False)
def _step_linearisation(links, cv, r, r_hat, rd_hat, phase, tw, jw):
    """The links' complete Jacobians at the step's converged ``r`` (and ``rd1``) and the factored
    matrix ``I + S (K1 + cv D1)`` of the link equations' derivative, into ``jw``."""
    for i in range(r.shape[0]):
        tw.drd[i] = rd_hat[i] + cv * (r[i] - r_hat[i])  # rd1, for the Jacobians
    link_jacobians(r, tw.drd, phase, links.kinds, links.params, links.omegas, links.dirs, jw.rd, jw.kmat, jw.dmat)
    _newton_matrix(links.S, jw.kmat, jw.dmat, cv, jw.jac, jw.piv, jw.lu_work)


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _invert(a, piv, work):
    """``a = a^-1`` in place by Gauss-Jordan elimination with partial pivoting (``piv``, ``work``:
    length m): the row interchanges, undone at the end as column interchanges in reverse order.
    The pivot row is copied to ``work`` so that the row updates are unit-stride and free of
    aliasing. A zero pivot gives inf/NaN."""
    m = a.shape[0]
    for k in range(m):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, m):
            v = abs(a[i, k])
            if v > big:
                big = v
                p = i
        piv[k] = p
        rk = a[k]
        if p != k:
            rp = a[p]
            for j in range(m):
                tmp = rk[j]
                rk[j] = rp[j]
                rp[j] = tmp
        inv = 1.0 / rk[k]
        rk[k] = 1.0
        for j in range(m):
            rk[j] *= inv
            work[j] = rk[j]
        for i in range(m):
            if i != k:
                ri = a[i]
                f = ri[k]
                ri[k] = 0.0
                for j in range(m):
                    ri[j] -= f * work[j]
    for k in range(m - 1, -1, -1):
        p = piv[k]
        if p != k:
            for i in range(m):
                ri = a[i]
                tmp = ri[k]
                ri[k] = ri[p]
                ri[p] = tmp


@njit(cache=True, _nrt=False)
def _response_matrix(S, kmat, dmat, cv, out, piv, work):
    """``out = (I + W S)^-1``, ``W = blockdiag(kmat + cv dmat)``: a step's link-force response
    (module docstring)."""
    m2 = S.shape[0]
    for l in range(kmat.shape[0]):
        k = kmat[l]
        d = dmat[l]
        s0 = S[2 * l]
        s1 = S[2 * l + 1]
        for i in range(2):
            row = out[2 * l + i]
            w0 = k[i, 0] + cv * d[i, 0]
            w1 = k[i, 1] + cv * d[i, 1]
            for c in range(m2):
                row[c] = w0 * s0[c] + w1 * s1[c]
            row[2 * l + i] += 1.0
    _invert(out, piv, work)


@njit(cache=True, _nrt=False)
def _replay_linearisation(links, cv, r, r_hat, rd_hat, phase, tw, jw, kmat, dmat, response):
    """The links' complete Jacobians at the step's converged ``r`` (and ``rd1``) and the step's
    response matrix ``(I + W S)^-1``, into one step's tape (``kmat``, ``dmat``, ``response``)."""
    for i in range(r.shape[0]):
        tw.drd[i] = rd_hat[i] + cv * (r[i] - r_hat[i])  # rd1, for the Jacobians
    link_jacobians(r, tw.drd, phase, links.kinds, links.params, links.omegas, links.dirs, jw.rd, kmat, dmat)
    _response_matrix(links.S, kmat, dmat, cv, response, jw.piv, jw.lu_work)


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _link_tangent_replayed(kmat, dmat, response, cv, tw, dg):
    """``dg1 = -(I + W S)^-1 (W dr_lin + D1 (drd_hat - cv dr_hat))`` of one vector from its
    ``dr_lin``, ``dr_hat``, ``drd_hat`` (in ``tw``) with a step's tape (module docstring)."""
    u = tw.dr
    for l in range(kmat.shape[0]):  # W dr_lin + D1 (drd_hat - cv dr_hat) = K1 dr_lin + D1 (drd_hat + cv (dr_lin - dr_hat))
        k = kmat[l]
        d = dmat[l]
        x0 = tw.r_lin[2 * l]
        x1 = tw.r_lin[2 * l + 1]
        y0 = tw.rd_hat[2 * l] + cv * (x0 - tw.r_hat[2 * l])
        y1 = tw.rd_hat[2 * l + 1] + cv * (x1 - tw.r_hat[2 * l + 1])
        for i in range(2):
            u[2 * l + i] = k[i, 0] * x0 + k[i, 1] * x1 + d[i, 0] * y0 + d[i, 1] * y1
    m2 = u.shape[0]
    for i in range(m2):
        row = response[i]
        acc = 0.0
        for c in range(m2):
            acc += row[c] * u[c]
        dg[i] = -acc


@njit(cache=True, _nrt=False)
def _advance_vectors(tangent, sc, fused, linear, loads0, links, t_0, t1, tw, jw, tape, step):
    """Every tangent vector through one step, with the step's linearisation in ``jw``
    (``step < 0``) or in ``tape`` at ``step`` (:func:`tangent_replay`)."""
    cv = sc.cv
    for j in range(tangent.dq.shape[0]):
        dq, dv, da, dg, aq = tangent.dq[j], tangent.dv[j], tangent.da[j], tangent.dg[j], tangent.aq[j]
        _predict(dq, dv, da, sc.dt, sc.am, sc.af, sc.gamma, sc.beta, sc.cq, cv, sc.cm, fused, tw.q_hat, tw.v_hat,
                 tw.uw, tw.uw_rows)
        if fused:
            linear_response_fused(linear, loads0, sc.af, sc.inv1f, t_0, t1, dq, tw.uw_rows, dg, tw.g_scaled, tw.q_lin)
        else:
            linear_rhs(linear, loads0, links, sc.af, sc.inv1f, t_0, t1, tw.uw, aq, dg, tw.rhs)
            _block_solve(linear.blk_start, linear.blk_inv, tw.rhs, tw.q_lin)
        link_predictors(links, fused, tw.q_lin, tw.q_hat, tw.v_hat, tw.g_scaled, tw.r_lin, tw.r_hat, tw.rd_hat)
        if step < 0:
            _link_tangent(links, cv, jw, tw, dg)
        else:
            _link_tangent_replayed(tape.kmat[step], tape.dmat[step], tape.response[step], cv, tw, dg)
        update_state(dq, dv, da, sc, fused, links, dg, tw.g_scaled, tw.q_lin, tw.q_hat, tw.v_hat, aq, tw.rhs)


@njit(cache=True, _nrt=False)
def tangent_step(tangent, sc, fused, linear, loads0, links, t_0, t1, r, r_hat, rd_hat, phase, tw, jw):
    """Advance every tangent vector by the step just taken, whose converged link coordinates are
    ``r`` with predictors ``r_hat``, ``rd_hat`` and link phases ``phase`` at ``t1``. ``linear``
    and ``loads0`` are the run's structure and loads with zero loads (:func:`zero_loads`)."""
    _step_linearisation(links, sc.cv, r, r_hat, rd_hat, phase, tw, jw)
    _advance_vectors(tangent, sc, fused, linear, loads0, links, t_0, t1, tw, jw, _NO_TAPE, -1)


#: every step's linearisation of a run (:func:`tangent_replay`): the links' complete Jacobians
#: ``kmat``, ``dmat`` (steps, L, 2, 2) and the response matrix ``(I + W S)^-1`` (steps, 2L, 2L;
#: module docstring); ``filled[0]`` whether they hold the run's yet
Linearisation = namedtuple("Linearisation", ["kmat", "dmat", "response", "filled"])


def linearisation_tape(n_steps: int, m2: int, nl: int) -> Linearisation:
    """An empty :class:`Linearisation` of ``n_steps`` steps (8 (2L)^2 + 64 L bytes a step)."""
    return Linearisation(np.empty((n_steps, nl, 2, 2)), np.empty((n_steps, nl, 2, 2)), np.empty((n_steps, m2, m2)),
                         np.zeros(1, dtype=np.bool_))


#: the tape of a run that carries its vectors (none: :func:`tangent_step`)
_NO_TAPE = linearisation_tape(0, 0, 0)


@njit(cache=True)
def tangent_replay(q0, v0, sc, n_steps, linear0, loads0, links, trajectory, tape, tangent):
    """Advance every tangent vector over ``n_steps`` steps of a run already made from ``(q0, v0)``
    (block order) with the scheme ``sc`` (:class:`~.schemes.Scheme`), whose link
    coordinates and predictors it kept (``trajectory``, :data:`~.generalized_alpha.Recording`):
    the tangent of that run, as carried along it (:func:`tangent_step`; the same numbers to
    rounding: the link phase is the step's response matrix's product, module docstring), without
    the run itself. The steps' linearisations are computed into ``tape`` the first time
    (:class:`Linearisation`) and read from it after that, so that a replay costs the vectors
    alone. ``linear0``, ``loads0``: the run's structure and loads without loads
    (:func:`zero_loads`)."""
    fused = linear0.blk_hist.shape[0] > 0
    n, m2, nl = q0.shape[0], links.dof_a.shape[0], links.kinds.shape[0]
    tw, jw = tangent_work(n, m2, nl)
    r0, rd0 = np.empty(m2), np.empty(m2)
    phase = np.zeros((nl, 2))
    _gather(q0, links.dof_a, links.dof_b, r0)
    _gather(v0, links.dof_a, links.dof_b, rd0)
    link_phases(0.0, links.kinds, links.params, links.omegas, links.angle0, phase)
    tangent_start(tangent, linear0, links, fused, r0, rd0, phase, tw, jw)
    taped = tape.filled[0]
    for step in range(n_steps):
        t_0 = step * sc.dt
        t1 = t_0 + sc.dt
        if not taped:  # the row's (r, r_hat, rd_hat), as _keep_links wrote them
            row = trajectory[step]
            link_phases(t1, links.kinds, links.params, links.omegas, links.angle0, phase)
            _replay_linearisation(links, sc.cv, row[:m2], row[m2:2 * m2], row[2 * m2:], phase, tw, jw,
                                  tape.kmat[step], tape.dmat[step], tape.response[step])
        _advance_vectors(tangent, sc, fused, linear0, loads0, links, t_0, t1, tw, jw, tape, step)
    tape.filled[0] = True


def zero_loads(linear, loads):
    """The run's structure and loads without loads (no constant force, no unbalance): what the
    tangent vectors see."""
    return (linear._replace(q_force=np.zeros_like(linear.q_force)),
            loads._replace(f_const=np.zeros_like(loads.f_const), exc_amp=np.zeros_like(loads.exc_amp)))
