"""FE core against closed forms: Timoshenko beam statics and dynamics, gyroscopics."""
import numpy as np
import pytest
import scipy.linalg as sla

from rotorstudy.engine.elements import BeamElement, Disk, shear_coefficient

E, NU, RHO = 2.1e11, 0.3, 7850.0


def beam_matrices(n_el, L, od, id_, spinning=False):
    """Assemble a straight beam of n_el equal elements (node DOFs x, y, rx, ry)."""
    n = 4 * (n_el + 1)
    M = np.zeros((n, n)); K = np.zeros((n, n)); G = np.zeros((n, n))
    els = [BeamElement((i, i + 1), L / n_el, od, id_, E, NU, RHO, spinning) for i in range(n_el)]
    for i, el in enumerate(els):
        idx = np.arange(4 * i, 4 * i + 8)
        M[np.ix_(idx, idx)] += el.M(); K[np.ix_(idx, idx)] += el.K(); G[np.ix_(idx, idx)] += el.G()
    return M, K, G, els[0]


def section(od, id_):
    A = np.pi / 4 * (od**2 - id_**2)
    I = np.pi / 64 * (od**4 - id_**4)
    kappa = shear_coefficient(NU, od, id_)
    return A, I, kappa * E / (2 * (1 + NU)) * A


@pytest.mark.parametrize("n_el", [1, 3, 10])
def test_cantilever_tip_deflection_is_exact_timoshenko(n_el):
    L, od, id_, P = 0.5, 0.08, 0.05, 1000.0
    _, K, _, _ = beam_matrices(n_el, L, od, id_)
    free = np.arange(4, K.shape[0])  # node 0 clamped
    f = np.zeros(K.shape[0]); f[4 * n_el + 1] = P  # tip load in y
    q = np.zeros_like(f); q[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
    A, I, kGA = section(od, id_)
    exact = P * L**3 / (3 * E * I) + P * L / kGA
    assert q[4 * n_el + 1] == pytest.approx(exact, rel=1e-10)
    # rx = -dy/dz: a +y tip load gives a negative rx rotation at the tip
    assert q[4 * n_el + 2] == pytest.approx(-P * L**2 / (2 * E * I), rel=1e-10)


def test_simply_supported_midspan_deflection():
    L, od, id_, P, n_el = 0.6, 0.05, 0.0, 500.0, 8
    _, K, _, _ = beam_matrices(n_el, L, od, id_)
    fixed = [0, 1, 4 * n_el, 4 * n_el + 1]  # x, y at both ends
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    f = np.zeros(K.shape[0]); mid = 4 * (n_el // 2); f[mid] = P
    q = np.zeros_like(f); q[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
    A, I, kGA = section(od, id_)
    assert q[mid] == pytest.approx(P * L**3 / (48 * E * I) + P * L / (4 * kGA), rel=1e-10)


def test_free_free_slender_beam_frequencies():
    L, od, n_el = 2.0, 0.02, 40
    M, K, _, _ = beam_matrices(n_el, L, od, 0.0)
    w2 = sla.eigh(K, M, eigvals_only=True)
    f = np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)
    A, I, _ = section(od, 0.0)
    f_elastic = f[f > 1.0]  # drop the rigid-body modes
    for k, bl in enumerate([4.730041, 7.853205]):
        exact = bl**2 / (2 * np.pi) * np.sqrt(E * I / (RHO * A * L**4))
        # x and y planes give each frequency twice; slender beam: shear and rotary inertia < 0.1 %
        assert f_elastic[2 * k] == pytest.approx(exact, rel=2e-3)
        assert f_elastic[2 * k + 1] == pytest.approx(exact, rel=2e-3)


@pytest.mark.parametrize("mode", [1, 2, 3])
def test_pinned_thick_beam_matches_timoshenko_dispersion(mode):
    """Simply supported Timoshenko beam: EI k^4 - rho A w^2 - rho I w^2 k^2 (1 + E/kG) + rho^2 I w^4/kG = 0."""
    L, od, n_el = 0.4, 0.08, 60  # L/d = 5: shear and rotary inertia matter
    M, K, _, _ = beam_matrices(n_el, L, od, 0.0)
    fixed = [0, 1, 4 * n_el, 4 * n_el + 1]
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    w2 = sla.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True)
    A, I, kGA = section(od, 0.0)
    kG = kGA / A
    k = mode * np.pi / L
    a4 = RHO**2 * I / kG
    a2 = -(RHO * A + RHO * I * k**2 * (1 + E / kG))
    a0 = E * I * k**4
    w2_exact = (-a2 - np.sqrt(a2**2 - 4 * a4 * a0)) / (2 * a4)
    eb = E * I * k**4 / (RHO * A)
    assert w2_exact < 0.95 * eb  # the check is meaningful: Timoshenko differs from Euler-Bernoulli
    assert w2[2 * (mode - 1)] == pytest.approx(w2_exact, rel=2e-3)


def test_euler_bernoulli_limit_as_shear_stiffness_grows():
    """phi = 12EI/(kGAL^2) -> 0: the element stiffness tends to the Euler-Bernoulli matrix."""
    L = 1.0
    errors = []
    for od in [0.2, 0.02, 0.002]:
        el = BeamElement((0, 1), L, od, 0.0, E, NU, RHO)
        I = np.pi / 64 * od**4
        eb = E * I / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                      [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
        kp = el._plane_stiffness()
        errors.append(np.max(np.abs(kp - eb)) / np.max(np.abs(eb)))
        assert errors[-1] == pytest.approx(el.phi, rel=0.5)  # error of order phi
    assert errors[0] > 10 * errors[1] > 100 * errors[2]


def test_element_matrix_properties():
    el = BeamElement((0, 1), 0.1, 0.05, 0.02, E, NU, RHO, spinning=True)
    for m in (el.M(), el.K()):
        assert np.allclose(m, m.T, atol=1e-14 * np.abs(m).max())
    assert np.all(np.linalg.eigvalsh(el.M()) > 0)
    assert np.all(np.linalg.eigvalsh(el.K()) > -1e-6 * np.abs(el.K()).max())
    assert np.allclose(el.G(), -el.G().T)
    assert np.abs(el.G()).max() > 0
    d = Disk(0, 2.0, 0.01, 0.02)
    assert np.allclose(d.G(), -d.G().T) and d.G()[2, 3] == 0.02


def test_forward_whirl_stiffens_backward_softens():
    """Overhung disk on a clamped shaft: the forward mode rises with speed, the backward one falls."""
    n_el, L = 6, 0.4
    M, K, G, _ = beam_matrices(n_el, L, 0.03, 0.0, spinning=True)
    tip = 4 * n_el
    d = Disk(n_el, 5.0, 0.05, 0.1)
    idx = np.arange(tip, tip + 4)
    M[np.ix_(idx, idx)] += d.M(); G[np.ix_(idx, idx)] += d.G()
    free = np.arange(4, M.shape[0])
    M, K, G = (X[np.ix_(free, free)] for X in (M, K, G))
    n = M.shape[0]

    def first_pair(omega):
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, omega * G)]])
        lam, vec = np.linalg.eig(A)
        keep = lam.imag > 0
        lam, vec = lam[keep], vec[:n, keep]
        o = np.argsort(lam.imag)[:2]
        out = {}
        for i in o:
            X, Y = vec[tip - 4, i], vec[tip - 3, i]
            out["forward" if np.imag(X * np.conj(Y)) > 0 else "backward"] = lam[i].imag
        return out

    w0 = first_pair(0.0)
    w1 = first_pair(2000.0)
    f0 = min(w0.values())
    assert w1["forward"] > f0 * 1.01
    assert w1["backward"] < f0 * 0.99
