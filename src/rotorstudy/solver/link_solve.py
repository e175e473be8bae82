"""The Newton solve of one step's link equations, on the link coordinates only.

A step of :mod:`rotorstudy.solver.generalized_alpha` leaves ``2 L`` unknowns, the link
coordinates ``r1 = r_lin + S g(r1, rd1, t1)`` (``S = B^T A^-1 B``, ``rd1`` affine in ``r1``).
:func:`link_solve` solves them by Newton with line search from the link forces extrapolated
linearly (``r_lin + S (2 g_n - g_(n-1))``: the error of that guess is the extrapolation error
times the small compliance ``S``). The Newton matrix ``I + S dg/dr`` is factored only when an
update contracts the residual by less than 10x or needs the line search, and is otherwise kept
from step to step (a chord iteration). The iteration stops after an update ``delta`` when
``|delta| < tol`` or when the error it leaves, ``theta/(1 - theta) |delta|`` with ``theta`` the
contraction last measured (at most ``CHECK_EVERY`` steps ago, floored at ``THETA_MIN``), is below
``tol`` (Hairer and Wanner, Solving ODEs II, IV.8). Then no further evaluation is made: the forces
are corrected to first order, ``g += (kmat + cv dmat) delta``. Otherwise the links are evaluated at
the new point, which also measures ``theta``.
"""
from __future__ import annotations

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
def _lu_factor(a, piv, work):
    """In-place LU with partial pivoting of a small dense matrix (``work``: length n).

    The pivot row is copied to ``work`` and the rows are updated through
    views indexed from 0, so that the inner loops are unit-stride, free of
    aliasing and of Numba's negative-index code.
    """
    n = a.shape[0]
    for k in range(n):
        below = a[k:, k]
        p = 0
        big = abs(below[0])
        for i in range(1, n - k):
            v = abs(below[i])
            if v > big:
                big = v
                p = i
        p += k
        piv[k] = p
        if p != k:
            rk = a[k]
            rp = a[p]
            for j in range(n):
                tmp = rk[j]
                rk[j] = rp[j]
                rp[j] = tmp
        d = a[k, k]
        if d == 0.0:
            continue
        inv = 1.0 / d
        m = n - k - 1
        pivot_row = a[k, k + 1:]
        for jj in range(m):
            work[jj] = pivot_row[jj]
        for i in range(k + 1, n):
            f = a[i, k] * inv
            a[i, k] = f
            row = a[i, k + 1:]
            for jj in range(m):
                row[jj] -= f * work[jj]


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _lu_solve(a, piv, b):
    """Solve in place with the factors of :func:`_lu_factor`."""
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        row = a[i]
        acc = 0.0
        for j in range(i):
            acc += row[j] * b[j]
        b[i] -= acc
    for i in range(n - 1, -1, -1):
        tail = a[i, i + 1:]  # views indexed from 0: no wraparound code in the loop
        x = b[i + 1:]
        acc = 0.0
        for j in range(n - 1 - i):
            acc += tail[j] * x[j]
        b[i] = (b[i] - acc) / a[i, i]


@njit(cache=True, fastmath={"reassoc", "contract"}, _nrt=False)
def _residual_sum(r, r_lin, S, g, res):
    """``res = r - r_lin - S g``; returns max ``|res|`` (inf if any is not finite)."""
    m2 = r.shape[0]
    norm = 0.0
    nan = False
    for i in range(m2):
        row = S[i]
        acc = 0.0
        for j in range(m2):
            acc += row[j] * g[j]
        v = r[i] - r_lin[i] - acc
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
    """Factor ``J = dR/dr = I + S blockdiag(kmat + cv dmat)`` in place into ``jac``."""
    m2 = S.shape[0]
    nl = kmat.shape[0]
    for i in range(m2):
        s_row = S[i]
        j_row = jac[i]
        for l in range(nl):
            sx = s_row[2 * l]
            sy = s_row[2 * l + 1]
            k = kmat[l]
            d = dmat[l]
            j_row[2 * l] = sx * (k[0, 0] + cv * d[0, 0]) + sy * (k[1, 0] + cv * d[1, 0])
            j_row[2 * l + 1] = sx * (k[0, 1] + cv * d[0, 1]) + sy * (k[1, 1] + cv * d[1, 1])
        j_row[i] += 1.0
    _lu_factor(jac, piv, work)



@njit(cache=True, _nrt=False)
def link_solve(r, r_lin, r_hat, rd_hat, cv, links, g, g_prev, phase, newton, work, memory):
    """Solve the step's link equations ``R(r) = r - r_lin - S g(r, rd(r)) = 0`` (module
    docstring), in place in ``r`` and ``g``, from the predictor ``r_lin + S (2 g_n - g_(n-1))``.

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
    # predictor r_lin + S (2 g_n - g_(n-1)), then g_prev <- g_n
    for i in range(m2):
        delta[i] = 2.0 * g[i] - g_prev[i]
        g_prev[i] = g[i]
    _affine_product(r_lin, S, delta, r)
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

