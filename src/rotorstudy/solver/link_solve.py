"""The Newton solve of one step's link equations, on the link coordinates only.

A step of :mod:`rotorstudy.solver.generalized_alpha` leaves ``2 L`` unknowns, the link
coordinates ``r1 = r_lin + S g(r1, rd1, t1)`` (``S = B^T A^-1 B``, ``rd1`` affine in ``r1``).
:func:`link_solve` solves them by Newton with line search from an *extrapolated Newton step*
(:func:`extrapolated_newton_predictor`): the link coordinates and forces extrapolated linearly
in time, ``r_ext = 2 r_n - r_(n-1)`` and ``g_ext = 2 g_n - g_(n-1)``, and the forces taken as
``g(r) ~ g_ext - W (r - r_ext)`` about them (``W = -dg/dr - cv dg/drd``, the links' tangent),
so that the step's equation becomes ``(I + S W)(r - r_ext) = r_lin + S g_ext - r_ext``, one solve
with the kept Newton matrix ``I + S W``, no evaluation. By each past step's own equation
``S g_k = r_k - r_lin_k``, the right-hand side is the second difference of the linear responses,
``r_lin - 2 r_lin_n + r_lin_(n-1)``: the predictor needs the last two linear responses, not the
forces, and no product with ``S``. Where no factored matrix is kept, the predictor is
``r_ext`` plus that difference, the linear response to the extrapolated forces ``r_lin + S g_ext``.
Of the two, the first follows the motion the contacts' stiffness allows within the step (the
linear response alone puts the coordinates where ``g_ext`` pushes them, however stiff the
contact that resists the move): at 8400 rpm on the reduced engine its error is a median 1.8e-10 m
against 2.2e-9 m.
The Newton matrix ``I + S dg/dr`` is factored only when an update contracts the residual by less
than 10x or needs the line search, and is otherwise kept from step to step (a chord iteration).
The iteration stops after an update ``delta`` when ``|delta| < tol`` or when the error it leaves,
``theta/(1 - theta) |delta|`` with ``theta`` the contraction last measured (at most
``CHECK_EVERY`` steps ago, floored at ``THETA_MIN``), is below ``tol`` (Hairer and Wanner, Solving
ODEs II, IV.8). Then no further evaluation is made: the forces are corrected to first order,
``g += (kmat + cv dmat) delta``. Otherwise the links are evaluated at the new point, which also
measures ``theta``. Its readable twin is :func:`extrapolated_newton_predictor_reference`.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..forces.links import link_forces

# Newton stopping test: floor of the contraction estimate, and the steps a measured one is
# trusted for (0.01 instead of 0.1 accepted errors that made Newton struggle at 6300 rpm)
THETA_MIN = 0.1
CHECK_EVERY = 8

# status codes of a step (and of the run)
OK = 0
NONFINITE = 1
SFD_CONTACT = 2
BOUND_EXCEEDED = 3
NEWTON_FAILED = 4

#: the Newton solve's options: tolerance on the link coordinates (m) and updates allowed per step
NewtonOptions = namedtuple("NewtonOptions", ["tol", "max_updates"])

#: the Newton solve's work arrays: the links' tangents (nl, 2, 2), the link velocities, residual,
#: update and trial point (2L), the Newton matrix, its pivots and the LU's row buffer
NewtonWork = namedtuple("NewtonWork", ["kmat", "dmat", "rd", "res", "delta", "r_try", "jac", "piv", "lu_work"])


@njit(cache=True)
def newton_work(m2, nl):
    """A :class:`NewtonWork` for ``m2`` link coordinates of ``nl`` links."""
    return NewtonWork(np.zeros((nl, 2, 2)), np.zeros((nl, 2, 2)), np.empty(m2), np.empty(m2), np.empty(m2),
                      np.empty(m2), np.empty((m2, m2)), np.zeros(m2, dtype=np.int64), np.empty(m2))


@njit(cache=True, _nrt=False)
def _gather(q, dof_a, dof_b, out):
    """Relative coordinates ``q[dof_a] - q[dof_b]`` (index -1 means ground)."""
    for i in range(out.shape[0]):
        v = q[dof_a[i]] if dof_a[i] >= 0 else 0.0
        if dof_b[i] >= 0:
            v -= q[dof_b[i]]
        out[i] = v


@njit(cache=True, fastmath={"contract"}, _nrt=False)
def _lu_factor(at, piv, work):
    """In-place LU with partial pivoting of a small dense matrix stored by columns.

    ``at[j]`` is column ``j`` of the matrix (``at`` is its transpose in C order), so that the
    elimination (LAPACK's ``getf2``: pivot search down a column, multipliers scaled in it, the
    trailing columns updated by it) and both triangular solves of :func:`_lu_solve` run along
    contiguous columns. On return ``at[j, j + 1:]`` holds the multipliers of ``L`` (unit
    diagonal), ``at[j, :j]`` and ``at[j, j]`` column ``j`` of ``U`` with the *reciprocal* of
    its pivot on the diagonal (a multiplication in the solve, not a division on its critical
    path); ``inf`` there for a zero pivot. ``piv[k]`` is the row exchanged with row ``k``.
    ``work`` (length n) holds the current column's multipliers during its updates.
    """
    n = at.shape[0]
    for k in range(n):
        col = at[k]
        p = k
        big = abs(col[k])
        for i in range(k + 1, n):
            v = abs(col[i])
            if v > big:
                big = v
                p = i
        piv[k] = p
        if p != k:
            for c in range(n):
                cc = at[c]
                tmp = cc[k]
                cc[k] = cc[p]
                cc[p] = tmp
        d = col[k]
        if d == 0.0:
            col[k] = math.inf
            continue
        inv = 1.0 / d
        col[k] = inv
        mult = col[k + 1:]  # views indexed from 0: unit-stride loops without wraparound code
        m = n - k - 1
        for i in range(m):
            v = mult[i] * inv
            mult[i] = v
            work[i] = v  # a copy the updates read: provably apart from the columns they write
        for c in range(k + 1, n):
            target = at[c, k + 1:]
            f = at[c, k]
            for i in range(m):
                target[i] -= f * work[i]


@njit(cache=True, fastmath={"contract"}, _nrt=False)
def _lu_solve(at, piv, b):
    """Solve ``A x = b`` in place with the column-stored factors of :func:`_lu_factor`.

    Both substitutions go four columns at a time: the block's four unknowns from its small
    triangle in registers, then one sweep over the rest of ``b`` with the block's four columns
    (one load and store of each entry per block instead of per column: the sweeps' chain of
    stores and loads is what a column at a time waits on). 290 -> 160 ns for 20 x 20 (AMD EPYC).
    """
    n = at.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    # L y = P b, L unit lower
    j0 = 0
    while j0 + 4 <= n:
        c0 = at[j0]
        c1 = at[j0 + 1]
        c2 = at[j0 + 2]
        c3 = at[j0 + 3]
        x0 = b[j0]
        x1 = b[j0 + 1] - c0[j0 + 1] * x0
        x2 = b[j0 + 2] - c0[j0 + 2] * x0 - c1[j0 + 2] * x1
        x3 = b[j0 + 3] - c0[j0 + 3] * x0 - c1[j0 + 3] * x1 - c2[j0 + 3] * x2
        b[j0 + 1] = x1
        b[j0 + 2] = x2
        b[j0 + 3] = x3
        for i in range(j0 + 4, n):
            b[i] -= c0[i] * x0 + c1[i] * x1 + c2[i] * x2 + c3[i] * x3
        j0 += 4
    for j in range(j0, n - 1):
        col = at[j]
        bj = b[j]
        for i in range(j + 1, n):
            b[i] -= col[i] * bj
    # U x = y, the reciprocals of U's pivots on its diagonal
    j1 = n
    while j1 >= 4:
        j0 = j1 - 4
        c0 = at[j0]
        c1 = at[j0 + 1]
        c2 = at[j0 + 2]
        c3 = at[j0 + 3]
        x3 = b[j0 + 3] * c3[j0 + 3]
        x2 = (b[j0 + 2] - c3[j0 + 2] * x3) * c2[j0 + 2]
        x1 = (b[j0 + 1] - c3[j0 + 1] * x3 - c2[j0 + 1] * x2) * c1[j0 + 1]
        x0 = (b[j0] - c3[j0] * x3 - c2[j0] * x2 - c1[j0] * x1) * c0[j0]
        b[j0] = x0
        b[j0 + 1] = x1
        b[j0 + 2] = x2
        b[j0 + 3] = x3
        for i in range(j0):
            b[i] -= c0[i] * x0 + c1[i] * x1 + c2[i] * x2 + c3[i] * x3
        j1 = j0
    for j in range(j1 - 1, -1, -1):
        col = at[j]
        bj = b[j] * col[j]
        b[j] = bj
        for i in range(j):
            b[i] -= col[i] * bj


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _matvec(S, x, out):
    """``out = S x`` for a small dense ``S``, two rows at a time (a load of ``x`` serves both)."""
    m = S.shape[0]
    nc = x.shape[0]
    for i in range(0, m - 1, 2):
        r0 = S[i]
        r1 = S[i + 1]
        a0 = 0.0
        a1 = 0.0
        for j in range(nc):
            a0 += r0[j] * x[j]
            a1 += r1[j] * x[j]
        out[i] = a0
        out[i + 1] = a1
    if m % 2 == 1:
        r0 = S[m - 1]
        a0 = 0.0
        for j in range(nc):
            a0 += r0[j] * x[j]
        out[m - 1] = a0


@njit(cache=True, _nrt=False)
def _residual_sum(r, r_lin, S, g, res):
    """``res = r - r_lin - S g``; returns max ``|res|`` (inf if any is not finite)."""
    _matvec(S, g, res)
    norm = 0.0
    nan = False
    for i in range(r.shape[0]):
        v = r[i] - r_lin[i] - res[i]
        res[i] = v
        av = abs(v)
        if av > norm:
            norm = av
        elif not av <= norm:
            nan = True
    return np.inf if nan else norm


@njit(cache=True)
def _link_status(eps, residual_norm):
    """``SFD_CONTACT`` if an SFD ring touched its housing, ``NONFINITE`` if the residual is not finite."""
    if eps >= 1.0:
        return SFD_CONTACT
    if not np.isfinite(residual_norm):
        return NONFINITE
    return OK


@njit(cache=True, _nrt=False)
def _residual(r, r_hat, rd_hat, cv, r_lin, S, phase, kinds, params, omegas, dirs, g, kmat, dmat, rd, res):
    """Evaluate the links at ``r`` and ``R(r) = r - r_lin - S g`` into ``res``; returns
    (max |R|, eps). The link velocities follow the Newmark relation ``rd = rd_hat + cv (r - r_hat)``.
    """
    for i in range(r.shape[0]):
        rd[i] = rd_hat[i] + cv * (r[i] - r_hat[i])
    eps = link_forces(r, rd, phase, kinds, params, omegas, dirs, g, kmat, dmat)
    norm = _residual_sum(r, r_lin, S, g, res)
    return norm, eps


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _affine_product(b, S, x, out):
    """``out = b + S x`` for a small dense ``S``."""
    m = b.shape[0]
    for i in range(m):
        row = S[i]
        acc = 0.0
        for j in range(x.shape[0]):
            acc += row[j] * x[j]
        out[i] = b[i] + acc


@njit(cache=True, _nrt=False)
def _newton_matrix(S, kmat, dmat, cv, jac, piv, work):
    """Factor ``J = dR/dr = I + S blockdiag(kmat + cv dmat)`` in place into ``jac``, stored by
    columns (``jac[c]`` is column ``c`` of ``J``, :func:`_lu_factor`)."""
    m2 = S.shape[0]
    nl = kmat.shape[0]
    for l in range(nl):
        k = kmat[l]
        d = dmat[l]
        w00 = k[0, 0] + cv * d[0, 0]
        w01 = k[0, 1] + cv * d[0, 1]
        w10 = k[1, 0] + cv * d[1, 0]
        w11 = k[1, 1] + cv * d[1, 1]
        cx = jac[2 * l]  # columns 2l, 2l+1: S[:, 2l:2l+2] times the link's block
        cy = jac[2 * l + 1]
        for i in range(m2):
            sx = S[i, 2 * l]
            sy = S[i, 2 * l + 1]
            cx[i] = sx * w00 + sy * w10
            cy[i] = sx * w01 + sy * w11
        cx[2 * l] += 1.0
        cy[2 * l + 1] += 1.0
    _lu_factor(jac, piv, work)



@njit(cache=True, _nrt=False)
def extrapolated_newton_predictor(r, r_prev, r_lin, lin_hist, jac, piv, have_jac, out):
    """The Newton solve's starting point (module docstring), into ``out``.

    ``r``, ``r_prev``: the link coordinates of the last step and of the one before (m); ``r_lin``
    this step's linear response and ``lin_hist`` (2, 2L) those of the last step and of the one
    before (m); ``jac``, ``piv`` the factored Newton matrix ``I + S W`` (:func:`_newton_matrix`)
    if ``have_jac``. Returns ``out = r_ext + (I + S W)^-1 (r_lin - 2 r_lin_n + r_lin_(n-1))``, or
    ``r_ext`` plus that difference without a factored matrix; the inputs are left as they are.
    """
    m2 = r.shape[0]
    for i in range(m2):
        out[i] = r_lin[i] - 2.0 * lin_hist[0, i] + lin_hist[1, i]
    if have_jac:
        _lu_solve(jac, piv, out)
    for i in range(m2):
        out[i] += 2.0 * r[i] - r_prev[i]


@njit(cache=True, _nrt=False)
def predictor_history(r, g, S, lin_hist):
    """The predictor's history at a run's start (link coordinates ``r``, forces ``g``): both past
    linear responses ``r - S g`` (the link equation's), so that the first step extrapolates from
    rest, ``r_ext = r`` and ``g_ext = g``."""
    _matvec(S, g, lin_hist[0])
    for i in range(r.shape[0]):
        lin_hist[0, i] = r[i] - lin_hist[0, i]
        lin_hist[1, i] = lin_hist[0, i]


def extrapolated_newton_predictor_reference(r, r_prev, g, g_prev, r_lin, S, W=None):
    """Readable twin of :func:`extrapolated_newton_predictor` in its first form (module docstring):
    ``r_ext + (I + S W)^-1 (r_lin + S g_ext - r_ext)`` from the last two steps' link coordinates
    and forces (NumPy; ``W``, the links' tangent (2L, 2L), or None for the linear response to the
    extrapolated forces, ``r_lin + S g_ext``)."""
    r_ext = 2.0 * np.asarray(r) - r_prev
    r_forced = r_lin + S @ (2.0 * np.asarray(g) - g_prev)
    if W is None:
        return r_forced
    return r_ext + np.linalg.solve(np.eye(len(r)) + S @ W, r_forced - r_ext)


@njit(cache=True, _nrt=False)
def link_solve(r, r_prev, r_lin, lin_hist, r_hat, rd_hat, cv, links, g, phase, newton, work, memory):
    """Solve the step's link equations ``R(r) = r - r_lin - S g(r, rd(r)) = 0`` (module
    docstring), in place in ``r`` and ``g``, from the extrapolated Newton step
    (:func:`extrapolated_newton_predictor`): ``r`` holds the last step's link coordinates on
    entry and ``r_prev`` those of the step before, ``lin_hist`` their linear responses; they move
    on by this step.

    ``links`` is the run's link table (:class:`~rotorstudy.solver.generalized_alpha.LinkTable`),
    ``newton`` its :class:`NewtonOptions`, ``work`` a :class:`NewtonWork`; ``memory`` what the
    solve carries from step to step: whether ``work.jac`` holds a factored Newton matrix still in
    use, the contraction ``theta`` last measured, and the steps since (module docstring).

    Returns
    -------
    (status, updates, evaluations, factorizations, eps_peak)
        ``OK``, ``NEWTON_FAILED`` or a link status; the Newton updates, link evaluations and
        LU factorizations it took; the largest SFD eccentricity ratio met.
    """
    kmat, dmat, rd, res, delta, r_try, jac, piv = (work.kmat, work.dmat, work.rd, work.res, work.delta, work.r_try,
                                                    work.jac, work.piv)
    S, kinds, params, omegas, dirs = links.S, links.kinds, links.params, links.omegas, links.dirs
    newton_tol = newton.tol
    have_jac = memory[0] != 0.0
    theta = memory[1]
    since_check = int(memory[2])
    m2 = r.shape[0]
    nl = kmat.shape[0]
    updates = 0
    evaluations = 0
    factorizations = 0
    eps_max = 0.0
    extrapolated_newton_predictor(r, r_prev, r_lin, lin_hist, jac, piv, have_jac, r_try)
    for i in range(m2):
        r_prev[i] = r[i]
        r[i] = r_try[i]
        lin_hist[1, i] = lin_hist[0, i]
        lin_hist[0, i] = r_lin[i]
    res_norm, eps = _residual(r, r_hat, rd_hat, cv, r_lin, S, phase, kinds, params, omegas, dirs, g, kmat, dmat, rd, res)
    evaluations += 1
    eps_max = max(eps_max, eps)
    status = _link_status(eps, res_norm)
    if status != OK:
        return status, updates, evaluations, factorizations, eps_max
    converged = res_norm == 0.0
    fresh = False
    for it in range(newton.max_updates):
        if converged:
            break
        if not have_jac:
            _newton_matrix(S, kmat, dmat, cv, jac, piv, work.lu_work)
            factorizations += 1
            have_jac = True
            fresh = True
        for i in range(m2):
            delta[i] = res[i]
        _lu_solve(jac, piv, delta)
        updates += 1
        worst = 0.0
        for i in range(m2):
            d = abs(delta[i])
            if not d <= worst:
                worst = d
        # converged when the update is below the tolerance, or when the error left
        # after it, estimated from the measured contraction theta as
        # theta / (1 - theta) |delta| (Hairer and Wanner's test), is; that estimate
        # is trusted for CHECK_EVERY steps after the contraction was last measured
        eta = theta / (1.0 - theta)
        if worst < newton_tol or (since_check < CHECK_EVERY and eta * worst < newton_tol):
            # step without another evaluation, forces to first order
            for l in range(nl):
                dx = delta[2 * l]
                dy = delta[2 * l + 1]
                g[2 * l] += ((kmat[l, 0, 0] + cv * dmat[l, 0, 0]) * dx
                             + (kmat[l, 0, 1] + cv * dmat[l, 0, 1]) * dy)
                g[2 * l + 1] += ((kmat[l, 1, 0] + cv * dmat[l, 1, 0]) * dx
                                 + (kmat[l, 1, 1] + cv * dmat[l, 1, 1]) * dy)
            for i in range(m2):
                r[i] -= delta[i]
            converged = True
            break
        lam = 1.0
        for ls in range(12):
            for i in range(m2):
                r_try[i] = r[i] - lam * delta[i]
            trial, eps = _residual(r_try, r_hat, rd_hat, cv, r_lin, S, phase, kinds, params, omegas, dirs, g, kmat, dmat, rd, res)
            evaluations += 1
            if trial < res_norm or not trial > 0.0 or not fresh:
                break
            lam *= 0.5
        if not fresh and not trial < res_norm:
            # a kept matrix that does not descend: back to r, refactor there
            have_jac = False
            res_norm, eps = _residual(r, r_hat, rd_hat, cv, r_lin, S, phase, kinds, params, omegas, dirs, g, kmat, dmat, rd, res)
            evaluations += 1
            continue
        eps_max = max(eps_max, eps)
        status = _link_status(eps, trial)
        if status != OK:
            return status, updates, evaluations, factorizations, eps_max
        # refresh the matrix when the update contracts poorly or needed the line search
        ratio = trial / res_norm
        if lam < 1.0 or ratio > 0.1:
            have_jac = False
        if lam == 1.0:
            theta = min(max(ratio, THETA_MIN), 0.5)
            since_check = 0
        for i in range(m2):
            r[i] = r_try[i]
        res_norm = trial
        if res_norm < newton_tol:
            converged = True
    if not converged:
        return NEWTON_FAILED, updates, evaluations, factorizations, eps_max
    memory[0] = 1.0 if have_jac else 0.0
    memory[1] = theta
    memory[2] = since_check + 1
    return OK, updates, evaluations, factorizations, eps_max

