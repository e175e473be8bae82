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

so ``q1 = q_lin + P g1`` with ``q_lin = A^-1 rhs`` (one sparse product and
one dense product with the pre-computed ``A^-1``) and ``P = A^-1 B``. Only
the ``2 L`` link coordinates are unknown: ``r1 = B^T q_lin + S g(r1, rd1, t1)``
with ``S = B^T P`` and ``rd1`` affine in ``r1``; a Newton iteration with line
search solves that small system. Accuracy alone sets ``dt``.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..forces.links import link_forces

# status codes returned by the kernel
OK = 0
NONFINITE = 1
SFD_CONTACT = 2
BOUND_EXCEEDED = 3
NEWTON_FAILED = 4


@njit(cache=True)
def _csr_matvec(indptr, indices, data, x, out):
    for i in range(out.shape[0]):
        acc = 0.0
        for j in range(indptr[i], indptr[i + 1]):
            acc += data[j] * x[indices[j]]
        out[i] = acc


@njit(cache=True)
def _gather(q, dof_a, dof_b, out):
    """Relative coordinates ``q[dof_a] - q[dof_b]`` (index -1 means ground)."""
    for i in range(out.shape[0]):
        v = q[dof_a[i]] if dof_a[i] >= 0 else 0.0
        if dof_b[i] >= 0:
            v -= q[dof_b[i]]
        out[i] = v


@njit(cache=True)
def _lu_factor(a, piv):
    """In-place LU with partial pivoting of a small dense matrix."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        d = a[k, k]
        if d == 0.0:
            continue
        for i in range(k + 1, n):
            a[i, k] /= d
            f = a[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]


@njit(cache=True)
def _lu_solve(a, piv, b):
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        acc = b[i]
        for j in range(i):
            acc -= a[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * b[j]
        b[i] = acc / a[i, i]


@njit(cache=True)
def _link_status(eps, residual_norm):
    """``SFD_CONTACT`` if an SFD ring touched its housing, ``NONFINITE`` if the residual is not finite."""
    if eps >= 1.0:
        return SFD_CONTACT
    if not np.isfinite(residual_norm):
        return NONFINITE
    return OK


@njit(cache=True)
def _residual(r, r_hat, rd_hat, cv, r_lin, S, t1, kinds, params, omegas, g, kmat, dmat, rd, res):
    """Evaluate the links at ``r`` and ``R(r) = r - r_lin - S g``; returns (max |R|, eps).

    The link velocities follow the Newmark relation ``rd = rd_hat + cv (r - r_hat)``.
    """
    m2 = r.shape[0]
    for i in range(m2):
        rd[i] = rd_hat[i] + cv * (r[i] - r_hat[i])
    eps = link_forces(r, rd, t1, kinds, params, omegas, g, kmat, dmat)
    norm = 0.0
    sg = S @ g
    for i in range(m2):
        acc = r[i] - r_lin[i] - sg[i]
        res[i] = acc
        if not abs(acc) <= norm:
            norm = abs(acc) if np.isfinite(acc) else np.inf
    return norm, eps


def alpha_parameters(rho_inf):
    """``alpha_m, alpha_f, gamma, beta`` of the generalized-alpha method for ``rho_inf`` in [0, 1]."""
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    return am, af, gamma, beta


def effective_matrix(K, Ct, M, dt, rho_inf):
    """The matrix ``A`` of one step (see the module docstring)."""
    am, af, gamma, beta = alpha_parameters(rho_inf)
    return K + gamma / (beta * dt) * Ct + (1.0 - am) / ((1.0 - af) * beta * dt * dt) * M


def history_operator(K, Ct, M, rho_inf):
    """``[M, Ct, -alpha_f K] / (1 - alpha_f)``: the step's right-hand side from ``[u; w; q0]``."""
    import scipy.sparse as sp

    am, af, gamma, beta = alpha_parameters(rho_inf)
    return sp.hstack([sp.csr_matrix(M), sp.csr_matrix(Ct), sp.csr_matrix(-af * K)]).tocsr() / (1.0 - af)


@njit(cache=True)
def _add_loads(rhs, coef, t, f_const, exc_dofs, exc_amp, exc_omega, exc_phase):
    """``rhs += coef * f(t)``: constant load plus the harmonic (unbalance) loads."""
    n = rhs.shape[0]
    for i in range(n):
        rhs[i] += coef * f_const[i]
    for e in range(exc_omega.shape[0]):
        ph = exc_omega[e] * t + exc_phase[e]
        rhs[exc_dofs[e, 0]] += coef * exc_amp[e] * np.cos(ph)
        rhs[exc_dofs[e, 1]] += coef * exc_amp[e] * np.sin(ph)


@njit(cache=True)
def _add_link_loads(rhs, coef, g, dof_a, dof_b):
    """``rhs += coef * B g``."""
    for j in range(g.shape[0]):
        if dof_a[j] >= 0:
            rhs[dof_a[j]] += coef * g[j]
        if dof_b[j] >= 0:
            rhs[dof_b[j]] -= coef * g[j]


@njit(cache=True)
def generalized_alpha_run(
    q, v, a, t0, dt, n_steps, rho_inf,
    h_ptr, h_idx, h_val, a_inv,
    f_const, exc_dofs, exc_amp, exc_omega, exc_phase,
    dof_a, dof_b, P, S, kinds, params, omegas,
    rec_dofs, rec_every, rec_q, rec_v,
    newton_tol, newton_max, bound,
):
    """Advance ``n_steps`` steps from ``(q, v, a)`` at ``t0``, in place.

    Parameters
    ----------
    q, v, a : ndarray (n,)
        State at ``t0`` (m, m/s, m/s^2); overwritten with the final state.
    dt : float
        Time step, s.
    rho_inf : float
        Spectral radius at infinite frequency, 0..1 (1: trapezoidal rule).
    h_ptr, h_idx, h_val : arrays
        CSR form of the history operator ``H = [M, Ct, -alpha_f K] / (1 - alpha_f)``
        (n, 3n), applied to ``[u; w; q0]`` (:func:`history_operator`).
    a_inv : ndarray (n, n)
        Inverse of the effective matrix ``A`` (:func:`effective_matrix`).
    f_const : ndarray (n,)
        Constant load (gravity), N.
    exc_dofs, exc_amp, exc_omega, exc_phase :
        Harmonic loads ``amp (cos, sin)(omega t + phase)`` on the ``(x, y)`` DOFs
        ``exc_dofs[e]`` (unbalances).
    dof_a, dof_b : int64 arrays (2 L,)
        DOFs of the first and second body of each link coordinate (-1: ground).
    P, S : ndarray
        ``A^-1 B`` (n, 2L) and ``B^T A^-1 B`` (2L, 2L).
    kinds, params, omegas : link table (see :mod:`rotorstudy.forces.links`).
    rec_dofs : int64 array
        DOFs recorded every ``rec_every`` steps into ``rec_q`` and ``rec_v``.
    newton_tol : float
        Convergence tolerance on the link coordinates, m.
    newton_max : int
    bound : ndarray (2 L,)
        Largest allowed ``|r|`` per link coordinate, m (a divergence guard).

    Returns
    -------
    status : int
        ``OK`` or the reason of the stop.
    step : int
        Steps completed.
    newton_total : int
        Newton iterations, summed over all steps.
    eps_peak : float
        Largest SFD eccentricity ratio met.
    """
    n = q.shape[0]
    m2 = dof_a.shape[0]
    nl = kinds.shape[0]
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    cq = 1.0 / (beta * dt * dt)  # a1 = cq (q1 - q_hat)
    cv = gamma / (beta * dt)  # v1 = v_hat + cv (q1 - q_hat)
    inv1f = 1.0 / (1.0 - af)
    q_hat = np.empty(n)
    v_hat = np.empty(n)
    uwq = np.empty(3 * n)
    rhs = np.empty(n)
    q_lin = np.empty(n)
    r_hat = np.empty(m2)
    rd_hat = np.empty(m2)
    r = np.empty(m2)
    rd = np.empty(m2)
    r_lin = np.empty(m2)
    g = np.zeros(m2)
    res = np.empty(m2)
    delta = np.empty(m2)
    r_try = np.empty(m2)
    jac = np.empty((m2, m2))
    piv = np.zeros(m2, dtype=np.int64)
    kmat = np.zeros((nl, 2, 2))
    dmat = np.zeros((nl, 2, 2))
    n_rec = 0
    newton_total = 0
    eps_peak = 0.0

    _gather(q, dof_a, dof_b, r)
    _gather(v, dof_a, dof_b, rd)
    eps_peak = link_forces(r, rd, t0, kinds, params, omegas, g, kmat, dmat)
    if eps_peak >= 1.0:
        return 2, 0, 0, eps_peak

    for step in range(n_steps):
        t_0 = t0 + step * dt
        t1 = t_0 + dt
        for i in range(n):
            q_hat[i] = q[i] + dt * v[i] + dt * dt * (0.5 - beta) * a[i]
            v_hat[i] = v[i] + dt * (1.0 - gamma) * a[i]
            uwq[i] = (1.0 - am) * cq * q_hat[i] - am * a[i]
            uwq[n + i] = (1.0 - af) * (cv * q_hat[i] - v_hat[i]) - af * v[i]
            uwq[2 * n + i] = q[i]
        _csr_matvec(h_ptr, h_idx, h_val, uwq, rhs)
        _add_loads(rhs, af * inv1f, t_0, f_const, exc_dofs, exc_amp, exc_omega, exc_phase)
        _add_link_loads(rhs, af * inv1f, g, dof_a, dof_b)
        _add_loads(rhs, 1.0, t1, f_const, exc_dofs, exc_amp, exc_omega, exc_phase)
        np.dot(a_inv, rhs, q_lin)
        _gather(q_lin, dof_a, dof_b, r_lin)
        _gather(q_hat, dof_a, dof_b, r_hat)
        _gather(v_hat, dof_a, dof_b, rd_hat)

        # Newton with line search on R(r) = r - r_lin - S g(r, rd(r)) = 0, started
        # from the second-order extrapolation r0 + dt rd0 + dt^2/2 ra0 = r_hat + beta dt^2 ra0
        for i in range(m2):
            ra0 = (a[dof_a[i]] if dof_a[i] >= 0 else 0.0) - (a[dof_b[i]] if dof_b[i] >= 0 else 0.0)
            r[i] = r_hat[i] + beta * dt * dt * ra0
        res_norm, eps = _residual(r, r_hat, rd_hat, cv, r_lin, S, t1, kinds, params, omegas,
                                  g, kmat, dmat, rd, res)
        eps_peak = max(eps_peak, eps)
        status = _link_status(eps, res_norm)
        if status != OK:
            return status, step, newton_total, eps_peak
        converged = res_norm == 0.0
        refresh = True
        for it in range(newton_max):
            if converged:
                break
            if refresh:
                # jac = I + S Kd, Kd = blockdiag(kmat + cv dmat)
                for i in range(m2):
                    for l in range(nl):
                        for b in range(2):
                            jac[i, 2 * l + b] = (
                                S[i, 2 * l] * (kmat[l, 0, b] + cv * dmat[l, 0, b])
                                + S[i, 2 * l + 1] * (kmat[l, 1, b] + cv * dmat[l, 1, b])
                            )
                    jac[i, i] += 1.0
                _lu_factor(jac, piv)
                refresh = False
            for i in range(m2):
                delta[i] = res[i]
            _lu_solve(jac, piv, delta)
            lam = 1.0
            for ls in range(12):
                for i in range(m2):
                    r_try[i] = r[i] - lam * delta[i]
                trial, eps = _residual(r_try, r_hat, rd_hat, cv, r_lin, S, t1, kinds, params, omegas,
                                       g, kmat, dmat, rd, res)
                if trial < res_norm or not trial > 0.0:
                    break
                lam *= 0.5
            newton_total += 1
            eps_peak = max(eps_peak, eps)
            status = _link_status(eps, trial)
            if status != OK:
                return status, step, newton_total, eps_peak
            # keep the Jacobian (chord step) while full steps contract well
            refresh = lam < 1.0 or trial > 0.1 * res_norm
            worst = 0.0
            for i in range(m2):
                d = abs(r_try[i] - r[i])
                if d > worst:
                    worst = d
                r[i] = r_try[i]
            res_norm = trial
            # a short step only counts as convergence if it was a full Newton step:
            # a step cut short by the line search says nothing about the residual
            if res_norm < newton_tol or (worst < newton_tol and lam == 1.0):
                converged = True
        if not converged:
            return 4, step, newton_total, eps_peak

        # full state update: q1 = q_lin + P g1 (dense product through BLAS)
        pg = P @ g
        for i in range(n):
            acc = q_lin[i] + pg[i]
            q[i] = acc
            a[i] = cq * (acc - q_hat[i])
            v[i] = v_hat[i] + dt * gamma * a[i]
        for i in range(m2):
            if not abs(r[i]) <= bound[i]:
                return 3 if np.isfinite(r[i]) else 1, step + 1, newton_total, eps_peak
        if rec_every > 0 and (step + 1) % rec_every == 0 and n_rec < rec_q.shape[0]:
            for k in range(rec_dofs.shape[0]):
                rec_q[n_rec, k] = q[rec_dofs[k]]
                rec_v[n_rec, k] = v[rec_dofs[k]]
            n_rec += 1
    return 0, n_steps, newton_total, eps_peak
