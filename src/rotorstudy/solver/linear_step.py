"""The linear part of a step of the generalized-alpha family (:mod:`.schemes`): the step's operators, built once per speed,
the kernels that give ``q_lin = A^-1 rhs`` each step (:mod:`rotorstudy.solver.generalized_alpha`),
and the step's linear phases around the link solve (:func:`link_predictors`,
:func:`update_state`), which the exact tangent of a step (:mod:`.tangent`) runs too; the step itself
takes its link predictors from the last step's link equation (:func:`link_predictors_after_solve`).

Two forms give the same step. The sparse form: the history ``rhs`` by one pass over the common
sparse pattern of ``M``, ``Ct`` and ``A`` (:func:`history_operator`), then ``A^-1 rhs`` by the
inverses of the diagonal blocks of ``A`` (:func:`block_order`). The fused form (reduced models,
:func:`use_fused_history`): two dense block products with ``A^-1 M`` and ``A^-1 Ct``
(:func:`fused_history_operator`) without forming ``rhs``.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..engine.assembly import uncoupled_blocks
from ..forces.common import cos_sin
from .link_solve import _affine_product, _gather

def effective_matrix(K, Ct, M, sc):
    """The matrix ``A = K + c_v Ct + c_m M`` of one step of the scheme whose constants are ``sc``
    (:class:`~.schemes.Scheme`; see the module docstring)."""
    return K + sc.cv * Ct + sc.cm * M


def history_operator(K, Ct, M, A, sc):
    """``M``, ``Ct`` and the effective matrix ``A`` on one sparse pattern, for the step's
    right-hand side.

    With ``K q0 = A q0 - c_v Ct q0 - c_m M q0`` (``A = K + c_v Ct + c_m M``,
    :func:`effective_matrix`) the history ``[M u + Ct w - alpha_f K q0] / (1 - alpha_f)``
    becomes ``[M (u + alpha_f c_m q0) + Ct (w + alpha_f c_v q0) - alpha_f A q0] / (1 - alpha_f)``,
    and ``A q0`` is known from the step before (``A q1 = rhs + B g1``): two
    sparse products per step instead of three.

    Returns
    -------
    (indptr, indices, values, a_values)
        CSR arrays of the union of the patterns of ``M``, ``Ct`` and ``K``;
        ``values[j] = (M / (1 - alpha_f), Ct / (1 - alpha_f))[i, indices[j]]``, shape (nnz, 2),
        and ``a_values[j] = A[i, indices[j]]``.
    """
    import scipy.sparse as sp

    blocks = [sp.csr_matrix(M) / (1.0 - sc.af), sp.csr_matrix(Ct) / (1.0 - sc.af), sp.csr_matrix(A)]
    pattern = (abs(sp.csr_matrix(M)) + abs(sp.csr_matrix(Ct)) + abs(sp.csr_matrix(K))).tocsr()
    pattern.sort_indices()
    rows = np.repeat(np.arange(pattern.shape[0]), np.diff(pattern.indptr))
    values = np.stack([np.asarray(b[rows, pattern.indices]).ravel() for b in blocks], axis=1)
    # unsigned column indices: Numba adds no negative-index wraparound to the gathers
    return (pattern.indptr.astype(np.int64), pattern.indices.astype(np.uint64),
            np.ascontiguousarray(values[:, :2]), np.ascontiguousarray(values[:, 2]))


@njit(cache=True, _nrt=False)
def _history_product(indptr, indices, values, uw, aq, c_aq, f_const, c_f, out):
    """``out = [M u' + Ct w'] / (1 - alpha_f) - c_aq A q0 + c_f f_const`` with the first two
    columns of :func:`history_operator`'s values applied to ``uw = (u', w')``."""
    for i in range(out.shape[0]):
        p0 = indptr[i]
        p1 = indptr[i + 1]
        cols = indices[p0:p1]  # views indexed from 0: no wraparound code in the loop
        vals = values[p0:p1]
        acc = c_f * f_const[i] - c_aq * aq[i]
        for j in range(p1 - p0):
            c = cols[j]
            acc += vals[j, 0] * uw[c, 0] + vals[j, 1] * uw[c, 1]
        out[i] = acc


@njit(cache=True, _nrt=False)
def _effective_product(indptr, indices, a_values, q, out):
    """``out = A q`` (``a_values`` of :func:`history_operator`)."""
    for i in range(out.shape[0]):
        acc = 0.0
        for j in range(indptr[i], indptr[i + 1]):
            acc += a_values[j] * q[indices[j]]
        out[i] = acc


@njit(cache=True, inline="always")
def _harmonic_load(e, coef0, t0, coef1, t1, exc_amp, exc_omega, exc_phase):
    """``(x, y)`` of ``coef0 f_e(t0) + coef1 f_e(t1)``, harmonic load ``e``'s
    ``amp (cos, sin)(omega t + phase)`` at a step's two instants, N; ``cos``/``sin`` from the
    table (:func:`~rotorstudy.forces.common.cos_sin`)."""
    c0, s0 = cos_sin(exc_omega[e] * t0 + exc_phase[e])
    c1, s1 = cos_sin(exc_omega[e] * t1 + exc_phase[e])
    amp = exc_amp[e]
    return amp * (coef0 * c0 + coef1 * c1), amp * (coef0 * s0 + coef1 * s1)


@njit(cache=True, _nrt=False)
def _add_harmonic_loads(rhs, coef0, t0, coef1, t1, exc_dofs, exc_amp, exc_omega, exc_phase):
    """``rhs += coef0 f_h(t0) + coef1 f_h(t1)``: the harmonic (unbalance) loads
    (:func:`_harmonic_load`) at their DOFs."""
    for e in range(exc_omega.shape[0]):
        fx, fy = _harmonic_load(e, coef0, t0, coef1, t1, exc_amp, exc_omega, exc_phase)
        rhs[exc_dofs[e, 0]] += fx
        rhs[exc_dofs[e, 1]] += fy


@njit(cache=True, _nrt=False)
def _add_link_loads(rhs, coef, g, dof_a, dof_b):
    """``rhs += coef * B g``."""
    for j in range(g.shape[0]):
        if dof_a[j] >= 0:
            rhs[dof_a[j]] += coef * g[j]
        if dof_b[j] >= 0:
            rhs[dof_b[j]] -= coef * g[j]


def block_order(A):
    """DOF order that makes ``A`` block diagonal by the blocks of its sparsity pattern.

    In the nonlinear-support model the rotors touch the static structure only
    through the nonlinear links, so ``A`` falls apart into independent blocks
    (the paper's engine: 32 + 32 + 44 + 44 DOFs); the integrator works in this
    order, where each block is a contiguous range.

    Returns
    -------
    (perm, starts)
        ``perm[k]``: the DOF at solver position ``k``; block ``b`` is positions
        ``starts[b]:starts[b+1]``.
    """
    groups = uncoupled_blocks(A)
    starts = np.concatenate([[0], np.cumsum([len(g) for g in groups])]).astype(np.int64)
    return np.concatenate(groups).astype(np.int64), starts


def block_inverse(A, starts):
    """Inverses of the diagonal blocks of a block-diagonal ``A`` (blocks ``starts[b]:starts[b+1]``),
    zero-padded to the largest block: shape (n_blocks, nmax, nmax)."""
    sizes = np.diff(starts)
    blocks = np.zeros((len(sizes), sizes.max(), sizes.max()))
    for b, (s0, nb) in enumerate(zip(starts[:-1], sizes)):
        blocks[b, :nb, :nb] = np.linalg.inv(A[s0:s0 + nb, s0:s0 + nb])
    return blocks


def column_ranges(P, starts):
    """For each column of ``P`` (block order) the two blocks holding its nonzeros, as
    position ranges ``(start1, stop1, start2, stop2)`` (a link couples at most two
    bodies, so at most two blocks; an unused range is empty)."""
    out = np.zeros((P.shape[1], 4), dtype=np.int64)
    for j in range(P.shape[1]):
        used = [b for b in range(len(starts) - 1) if np.any(P[starts[b]:starts[b + 1], j] != 0.0)]
        if len(used) > 2:
            raise ValueError(f"column {j} of A^-1 B reaches {len(used)} blocks; a link couples two bodies")
        for k, b in enumerate(used):
            out[j, 2 * k:2 * k + 2] = starts[b], starts[b + 1]
    return out


# blocks above this size go through BLAS; below it a loop the compiler vectorizes is faster
_BLAS_BLOCK = 64


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _block_solve(starts, blocks, rhs, out):
    """``out = A^-1 rhs`` for blocks of at most ``_BLAS_BLOCK`` DOFs (:func:`block_inverse`).
    Reassociation lets the row sums vectorize; no NaN/inf assumption is made."""
    for b in range(starts.shape[0] - 1):
        s0 = starts[b]
        nb = starts[b + 1] - s0
        blk = blocks[b]
        x = rhs[s0:s0 + nb]
        for i in range(nb):
            row = blk[i]
            acc = 0.0
            for j in range(nb):
                acc += row[j] * x[j]
            out[s0 + i] = acc


@njit(cache=True)
def _block_solve_blas(starts, blocks, rhs, out, xb, yb):
    """:func:`_block_solve` through BLAS, for large blocks (``xb``, ``yb``: padded work arrays)."""
    nmax = blocks.shape[1]
    for b in range(starts.shape[0] - 1):
        s0 = starts[b]
        nb = starts[b + 1] - s0
        for j in range(nmax):
            xb[j] = rhs[s0 + j] if j < nb else 0.0
        np.dot(blocks[b], xb, yb)
        for i in range(nb):
            out[s0 + i] = yb[i]


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _add_columns(PT, ranges, g, out):
    """``out += P g`` with ``PT = P^T`` and each column's nonzero ranges (:func:`column_ranges`)."""
    for j in range(g.shape[0]):
        gj = g[j]
        for k in range(2):
            s0 = ranges[j, 2 * k]
            s1 = ranges[j, 2 * k + 1]
            col = PT[j, s0:s1]  # views: unit stride from 0, no wraparound code
            dst = out[s0:s1]
            for i in range(s1 - s0):
                dst[i] += col[i] * gj


def use_fused_history(blk_start, nnz) -> bool:
    """Whether the step's linear part is cheaper as two dense block products with
    ``A^-1 M`` and ``A^-1 Ct`` (:func:`fused_history_operator`) than as the sparse history
    product and the block solve.

    Measured per entry: a sparse nonzero (two columns, gathered) costs about five times a
    dense multiply-add, so the fused form pays when ``sum nb^2 < 4 nnz``: for the reduced
    models (dense blocks, few DOFs), not for the assembled beam model (sparse, 32-44 DOF
    blocks) nor its linear-support variant (one 152-DOF block).
    """
    sizes = np.diff(blk_start)
    return int((sizes * sizes).sum()) < 4 * int(nnz)


def fused_history_operator(M, Ct, A, starts, sc):
    """The blocks of ``A^-1 M / (1 - alpha_f)`` and ``A^-1 Ct / (1 - alpha_f)`` (block order),
    zero-padded to the largest block: shape (n_blocks, 2, nmax, nmax).

    With them the step's ``q_lin = A^-1 rhs`` (module docstring) is
    ``H_M u' + H_C w' - alpha_f/(1 - alpha_f) q0 + A^-1 (loads)`` without forming ``rhs``.
    """
    sizes = np.diff(starts)
    out = np.zeros((len(sizes), 2, sizes.max(), sizes.max()))
    for b, (s0, nb) in enumerate(zip(starts[:-1], sizes)):
        blk = slice(s0, s0 + nb)
        Ab = A[blk, blk]
        out[b, 0, :nb, :nb] = np.linalg.solve(Ab, M[blk, blk]) / (1.0 - sc.af)
        out[b, 1, :nb, :nb] = np.linalg.solve(Ab, Ct[blk, blk]) / (1.0 - sc.af)
    return out


def harmonic_columns(blk_inv, starts, exc_dofs):
    """``A^-1 e_d`` for the ``x`` and ``y`` DOF ``d`` of every harmonic load: shape (n_exc, 2, n),
    zero outside the DOF's block (``blk_inv``: :func:`block_inverse`)."""
    n = int(starts[-1])
    out = np.zeros((len(exc_dofs), 2, n))
    for e, pair in enumerate(exc_dofs):
        for k, d in enumerate(pair):
            b = int(np.searchsorted(starts, d, side="right")) - 1
            s0, s1 = starts[b], starts[b + 1]
            out[e, k, s0:s1] = blk_inv[b, : s1 - s0, d - s0]
    return out


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _fused_history(starts, blocks, uw, q, c_q, q_force, out):
    """``out = H_M u' + H_C w' - c_q q0 + q_force`` by blocks (:func:`fused_history_operator`);
    ``uw`` holds ``u'`` and ``w'`` as rows (2, n), so that both products are unit-stride.
    Two rows at a time: each load of ``u'`` and ``w'`` serves two rows (0.97 -> 0.70 us on the
    reduced paper engine, AMD EPYC)."""
    for b in range(starts.shape[0] - 1):
        s0 = starts[b]
        nb = starts[b + 1] - s0
        hm = blocks[b, 0]
        hc = blocks[b, 1]
        u = uw[0, s0:s0 + nb]
        w = uw[1, s0:s0 + nb]
        for i in range(0, nb - 1, 2):
            m0 = hm[i]
            c0 = hc[i]
            m1 = hm[i + 1]
            c1 = hc[i + 1]
            a0 = 0.0
            a1 = 0.0
            for j in range(nb):
                a0 += m0[j] * u[j] + c0[j] * w[j]
                a1 += m1[j] * u[j] + c1[j] * w[j]
            out[s0 + i] = a0 - c_q * q[s0 + i] + q_force[s0 + i]
            out[s0 + i + 1] = a1 - c_q * q[s0 + i + 1] + q_force[s0 + i + 1]
        if nb % 2 == 1:
            i = nb - 1
            m0 = hm[i]
            c0 = hc[i]
            a0 = 0.0
            for j in range(nb):
                a0 += m0[j] * u[j] + c0[j] * w[j]
            out[s0 + i] = a0 - c_q * q[s0 + i] + q_force[s0 + i]


@njit(cache=True, _nrt=False)
def _add_harmonic_response(q_lin, coef0, t0, coef1, t1, exc_dofs, exc_cols, exc_amp, exc_omega, exc_phase, starts):
    """``q_lin += A^-1 (coef0 f_h(t0) + coef1 f_h(t1))`` (:func:`_harmonic_load`) with the
    columns of :func:`harmonic_columns`, each over the block of its DOF only: one sweep a column
    for both instants."""
    for e in range(exc_omega.shape[0]):
        fx, fy = _harmonic_load(e, coef0, t0, coef1, t1, exc_amp, exc_omega, exc_phase)
        for k in range(2):
            f = fx if k == 0 else fy
            d = exc_dofs[e, k]
            b = 0
            while starts[b + 1] <= d:
                b += 1
            col = exc_cols[e, k]
            for i in range(starts[b], starts[b + 1]):
                q_lin[i] += f * col[i]


@njit(cache=True, _nrt=False)
def linear_rhs(linear, loads, links, af, inv1f, t_0, t1, uw, aq, g, rhs):
    """The step's ``rhs`` in the sparse form (:class:`~.generalized_alpha.LinearStructure`,
    :class:`~.generalized_alpha.Loads`, :class:`~.generalized_alpha.LinkTable`): the history
    with the loads at ``t1`` plus ``alpha_f / (1 - alpha_f)`` times those at ``t_0``, the last
    step's link loads ``alpha_f / (1 - alpha_f) B g0`` included."""
    _history_product(linear.h_ptr, linear.h_idx, linear.h_val, uw, aq, af * inv1f, loads.f_const, inv1f, rhs)
    _add_harmonic_loads(rhs, af * inv1f, t_0, 1.0, t1, loads.exc_dofs, loads.exc_amp, loads.exc_omega, loads.exc_phase)
    _add_link_loads(rhs, af * inv1f, g, links.dof_a, links.dof_b)


@njit(cache=True, _nrt=False)
def linear_response_fused(linear, loads, af, inv1f, t_0, t1, q, uw_rows, g, g_scaled, q_lin):
    """``q_lin = A^-1 rhs`` in the fused form, the last step's link loads left out: they are
    ``alpha_f / (1 - alpha_f) P g0``, kept in ``g_scaled`` and added with ``P g1``."""
    _fused_history(linear.blk_start, linear.blk_hist, uw_rows, q, af * inv1f, linear.q_force, q_lin)
    _add_harmonic_response(q_lin, af * inv1f, t_0, 1.0, t1, loads.exc_dofs, loads.exc_cols, loads.exc_amp,
                           loads.exc_omega, loads.exc_phase, linear.blk_start)
    for i in range(g.shape[0]):
        g_scaled[i] = af * inv1f * g[i]


@njit(cache=True, _nrt=False)
def link_predictors(links, fused, q_lin, q_hat, v_hat, g_scaled, r_lin, r_hat, rd_hat):
    """``r_lin = B^T q_lin`` (fused: ``+ S alpha_f / (1 - alpha_f) g0``, as ``B^T P = S``) and the
    link coordinates' Newmark predictors."""
    _gather(q_lin, links.dof_a, links.dof_b, r_lin)
    if fused:
        _affine_product(r_lin, links.S, g_scaled, r_lin)
    _gather(q_hat, links.dof_a, links.dof_b, r_hat)
    _gather(v_hat, links.dof_a, links.dof_b, rd_hat)


@njit(cache=True, _nrt=False)
def link_predictors_after_solve(links, fused, q_lin, q_hat, v_hat, c_g, r0, lin_hist, r_lin, r_hat, rd_hat):
    """:func:`link_predictors` for a step that follows a solved one: the fused form's ``S c_g g0``
    (``c_g = alpha_f / (1 - alpha_f)``) from the last step's own link equation,
    ``S g0 = r0 - r_lin0`` (its solution ``r0`` and linear response ``r_lin0 = lin_hist[0]``, the
    link solve's history, m), instead of a product with ``S``. The link solve leaves that
    equation's residual of the order of its tolerance, and ``r_lin`` moves by ``c_g`` times it; the
    step's state ``q1 = q_lin + P g1 + c_g P g0`` keeps the exact forces. The same identity gives
    the Newton predictor its history (:func:`~.link_solve.extrapolated_newton_predictor`); at a
    run's start, where that history is ``r0 - S g0`` (:func:`~.link_solve.predictor_history`), it
    is exact."""
    _gather(q_lin, links.dof_a, links.dof_b, r_lin)
    if fused:
        for i in range(r_lin.shape[0]):
            r_lin[i] += c_g * (r0[i] - lin_hist[0, i])
    _gather(q_hat, links.dof_a, links.dof_b, r_hat)
    _gather(v_hat, links.dof_a, links.dof_b, rd_hat)


@njit(cache=True, _nrt=False)
def update_state(q, v, a, sc, fused, links, g, g_scaled, q_lin, q_hat, v_hat, aq, rhs):
    """``q1 = q_lin + P g1`` (fused: ``+ alpha_f / (1 - alpha_f) P g0``), the Newmark updates of
    ``a`` and ``v``, and (sparse form) ``A q1 = rhs + B g1`` for the next step's history."""
    if fused:
        for i in range(g.shape[0]):
            g_scaled[i] += g[i]
        _add_columns(links.PT, links.p_ranges, g_scaled, q_lin)
    else:
        _add_columns(links.PT, links.p_ranges, g, q_lin)
        for i in range(q.shape[0]):
            aq[i] = rhs[i]
        _add_link_loads(aq, 1.0, g, links.dof_a, links.dof_b)
    cq, dt, gamma = sc.cq, sc.dt, sc.gamma
    for i in range(q.shape[0]):
        acc = q_lin[i]
        q[i] = acc
        a[i] = cq * (acc - q_hat[i])
        v[i] = v_hat[i] + dt * gamma * a[i]
