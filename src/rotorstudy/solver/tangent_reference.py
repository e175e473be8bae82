"""The readable dense twin of the step's exact tangent (:mod:`.tangent`), for the tests: the
scheme's equations differentiated by hand and solved with dense NumPy algebra, one step at a
time, sharing no code with the kernels it checks.
"""
import numpy as np

from .schemes import time_scheme
from .stepping import advance


def step_tangent_reference(system, state, dx, steps: int = 1, newton_tol: float = 1e-13):
    """The readable twin: the tangent of ``steps`` steps from ``state`` of the rows of
    ``dx = (dq, dv, da)`` (k, 3n; assembly order), by dense NumPy algebra from the
    scheme's equations, one step at a time (each primal step by :func:`~.stepping.advance` with
    the link solve's tolerance ``newton_tol``). ``dg0`` follows from ``(dq, dv)`` at the state.
    Returns the rows ``(dq, dv, da)`` after the steps (k, 3n). For tests: slow."""
    n = system.n
    asm = system.assembly
    M, K, Ct, B = asm.M, asm.K, system.Ct, system.B
    dt = system.dt
    am, af, gamma, beta = time_scheme(system.case.integration).parameters()
    cq = 1.0 / (beta * dt * dt)
    cv = gamma / (beta * dt)
    cm = (1.0 - am) * cq / (1.0 - af)
    A = K + cv * Ct + cm * M
    Ainv_B = np.linalg.solve(A, B)
    S = B.T @ Ainv_B
    nl = system.links.n

    def jacobians(st):
        _, km, dm, _ = system.link_state(st.q, st.v, st.angles, complete=True)
        blk = np.zeros((2 * nl, 2 * nl))
        dblk = np.zeros((2 * nl, 2 * nl))
        for l in range(nl):
            blk[2 * l:2 * l + 2, 2 * l:2 * l + 2] = km[l]
            dblk[2 * l:2 * l + 2, 2 * l:2 * l + 2] = dm[l]
        return blk, dblk

    dx = np.atleast_2d(np.asarray(dx, float))
    dq, dv, da = dx[:, :n].T.copy(), dx[:, n:2 * n].T.copy(), dx[:, 2 * n:].T.copy()
    st = state.copy()
    K0, D0 = jacobians(st)
    dg = -K0 @ (B.T @ dq) - D0 @ (B.T @ dv)
    for _ in range(steps):
        advance(system, st, 1, newton_tol=newton_tol)
        K1, D1 = jacobians(st)
        dq_hat = dq + dt * dv + dt * dt * (0.5 - beta) * da
        dv_hat = dv + dt * (1.0 - gamma) * da
        du = (1.0 - am) * cq * dq_hat - am * da + af * cm * dq
        dw = (1.0 - af) * (cv * dq_hat - dv_hat) - af * dv + af * cv * dq
        drhs = (M @ du + Ct @ dw - af * (A @ dq) + af * (B @ dg)) / (1.0 - af)
        dq_lin = np.linalg.solve(A, drhs)
        dr_lin, dr_hat, drd_hat = B.T @ dq_lin, B.T @ dq_hat, B.T @ dv_hat
        J = np.eye(2 * nl) + S @ (K1 + cv * D1)
        dr1 = np.linalg.solve(J, dr_lin - S @ D1 @ (drd_hat - cv * dr_hat))
        dg = -K1 @ dr1 - D1 @ (drd_hat + cv * (dr1 - dr_hat))
        dq1 = dq_lin + Ainv_B @ dg
        da = cq * (dq1 - dq_hat)
        dv = dv_hat + cv * (dq1 - dq_hat)
        dq = dq1
    return np.hstack([dq.T, dv.T, da.T])
