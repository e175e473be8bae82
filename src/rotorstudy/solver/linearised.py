"""The engine linearised about its static equilibrium: decay times and unbalance response.

The nonlinear links are replaced by their tangent at the gravity-loaded
static equilibrium:

- a rolling bearing by its contact stiffness averaged over one ball pitch of
  the cage (the varying compliance averaged out);
- a squeeze-film damper by the damping of its pi-film for a small whirl
  about the static eccentricity ``eps``,
  ``c = (pi / 2) mu R L^3 / (C^3 (1 - eps^2)^(3/2))`` (short bearing; the
  radial film force is of second order in the whirl amplitude);
- a rub by its stiffness at the static position (zero while the gap is open),
  averaged over one blade pitch.

Two uses: :func:`decay_time`, the time constant of the least-damped mode at a
speed (how long a transient takes to die out; it sets how far apart the
windows of the steady-state test are), and :func:`unbalance_response`, the
steady response to the unbalances over a speed range, whose first peak
estimates a critical speed cheaply (the calibration uses it; the nonlinear
sweeps check it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..forces import kinds
from ..forces.links import element_count, link_forces
from .system import System, static_equilibrium

#: cage (or blade) positions sampled per element pitch for the averaged stiffness: the contact
#: stiffness of an element entering its clearance grows as sqrt(overlap), and the midpoint rule's
#: error of such an onset falls as N^-1.5; 4096 samples put the average within 1e-4 of the exact
#: one (tests/test_solver.py, against adaptive quadrature); 16 left it 3.4 % low on 8 balls
PITCH_SAMPLES = 4096


@dataclass
class LinearisedLinks:
    """Tangent of the link forces at the static equilibrium ``q_static`` (full DOF space).

    ``K`` (N/m) and ``C`` (N s/m) are to be added to the assembly's matrices;
    ``k_links`` and ``c_links`` are the per-link 2x2 blocks.
    """

    q_static: np.ndarray
    K: np.ndarray
    C: np.ndarray
    k_links: np.ndarray
    c_links: np.ndarray


def linearised_links(system: System, q_static: np.ndarray | None = None) -> LinearisedLinks:
    """The links' stiffness and damping at the static equilibrium (see the module docstring)."""
    q = static_equilibrium(system) if q_static is None else q_static
    L = system.links
    nl = L.n
    r = system.B.T @ q
    zero = np.zeros(2 * nl)
    k_links = np.zeros((nl, 2, 2))
    c_links = np.zeros((nl, 2, 2))
    g = np.zeros(2 * nl)
    phase = np.zeros((nl, 2))
    pitch = np.array([2.0 * np.pi / (element_count(L.kinds[l], L.params[l]) or 1.0) for l in range(nl)])
    for j in range(PITCH_SAMPLES):
        angle = pitch * ((j + 0.5) / PITCH_SAMPLES)  # midpoints of the pitch
        phase[:, 0], phase[:, 1] = np.cos(angle), np.sin(angle)
        kmat = np.zeros((nl, 2, 2))
        dmat = np.zeros((nl, 2, 2))
        link_forces(r, zero, phase, L.kinds, L.params, system.omegas, L.dirs, g, kmat, dmat)
        k_links += kmat / PITCH_SAMPLES
    for l in range(nl):  # each kind's tangent from the cage-averaged kernel stiffness and its damping
        k_links[l], c_links[l] = kinds.by_code(L.kinds[l]).linearised(L.params[l], r[2 * l:2 * l + 2], k_links[l],
                                                                        dmat[l])
    Kd = np.zeros((2 * nl, 2 * nl))
    Cd = np.zeros((2 * nl, 2 * nl))
    for l in range(nl):
        Kd[2 * l:2 * l + 2, 2 * l:2 * l + 2] = k_links[l]
        Cd[2 * l:2 * l + 2, 2 * l:2 * l + 2] = c_links[l]
    B = system.B
    return LinearisedLinks(q_static=q, K=B @ Kd @ B.T, C=B @ Cd @ B.T, k_links=k_links, c_links=c_links)


def first_order_matrix(M: np.ndarray, K: np.ndarray, D: np.ndarray) -> np.ndarray:
    """``[[0, I], [-M^-1 K, -M^-1 D]]``: ``M q'' + D q' + K q = f`` as ``z' = A z + (0, M^-1 f)``
    with ``z = (q, q')``."""
    n = len(M)
    minv = np.linalg.inv(M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -minv @ K
    A[n:, n:] = -minv @ D
    return A


def state_matrix(system: System, lin: LinearisedLinks) -> np.ndarray:
    """First-order matrix ``[[0, I], [-M^-1 K, -M^-1 (Ct + C_links)]]`` at the system's speed."""
    a = system.assembly
    return first_order_matrix(a.M, a.K + lin.K, system.Ct + lin.C)


def unbalance_load(system: System, spool: str, w: float) -> np.ndarray:
    """Complex load phasor (N, full DOFs) of ``spool``'s unbalances whirling forward at ``w``
    (rad/s): ``F_x = U w^2 exp(i phase)``, ``F_y = -i F_x`` at each unbalance's node."""
    names = list(system.engine.spools)
    F = np.zeros(system.n, complex)
    for (ix, jy), value, ph, sp in zip(system.exc_dofs, system.exc_amp / system.exc_omega ** 2,
                                      system.exc_phase, system.exc_spool):
        if names[sp] == spool:
            F[ix] += value * w * w * np.exp(1j * ph)
            F[jy] += -1j * value * w * w * np.exp(1j * ph)
    return F


#: modes slower than this (Hz) are left out of the decay time: the static linearisation leaves a
#: journal that rests in one bearing with its others inside their clearance free to pivot (a
#: zero-frequency mode), which the running engine's contacts hold; it is not a transient
MIN_MODE_HZ = 1.0


def decay_time(system: System, lin: LinearisedLinks | None = None) -> float:
    """Time constant (s) of the least-damped mode of the linearised engine at the system's speed.

    ``1 / min(-Re lambda)`` over the eigenvalues of :func:`state_matrix` with
    ``|lambda| >= 2 pi MIN_MODE_HZ``: a transient of that mode falls by ``e``
    in this time. ``+inf`` if that mode is undamped (a rotor floating in its
    clearance), ``-inf`` if it grows (oil whip, say): a growth rate above
    ``UNDAMPED_RTOL`` of its frequency. The caller caps it.
    """
    lin = linearised_links(system) if lin is None else lin
    lam = np.linalg.eigvals(state_matrix(system, lin))
    lam = lam[np.abs(lam) >= 2 * np.pi * MIN_MODE_HZ]
    if not len(lam):
        return float("inf")
    least = lam[int(np.argmin(-lam.real))]
    sigma = float(-least.real)
    if sigma > 0:
        return 1.0 / sigma
    return float("-inf") if sigma < -UNDAMPED_RTOL * abs(least) else float("inf")


#: a mode whose growth rate is below this fraction of its frequency is undamped, not unstable
#: (the eigenvalues of an undamped mode come out with real parts of rounding size, ~1e-17 of it)
UNDAMPED_RTOL = 1e-9


def unbalance_response(system: System, rpms, nodes, lin: LinearisedLinks | None = None,
                       spool: str | None = None) -> np.ndarray:
    """Peak-to-peak ``y`` displacement (m) of ``nodes`` in the linearised engine at each speed.

    Each unbalance drives its spool's 1x forward circular load; the responses to the unbalances
    of one spool add as phasors ``Y_s``, and the responses of different spools have different
    frequencies: the peak-to-peak is that of ``y(t) = sum_s Re(Y_s exp(i w_s t))`` over the
    spools' common period (:func:`two_frequency_peak_to_peak`; ``2 sum |Y_s|`` is its upper
    bound). Gyroscopic terms follow the speed; the links stay linearised at the static
    equilibrium of ``system``. With ``spool``, only that spool's unbalances: the response at its
    own order, whose peak-to-peak is ``2 |Y|`` (a rotordynamicist's critical speed).

    Returns
    -------
    ndarray (len(rpms), len(nodes))
    """
    from ..engine.kinematics import RPM, spool_speeds

    from ..engine.assembly import linear_bearing_matrices

    lin = linearised_links(system) if lin is None else lin
    a = system.assembly
    K = a.K + lin.K
    C0 = a.C + lin.C
    # the linear bearings are in lin at the system's own speed; each speed takes its own table row
    K_built, C_built = linear_bearing_matrices(a, system.speeds) if system.engine.linear_bearings else (0.0, 0.0)
    iy = a.dofs.indices([(n, "y") for n in nodes])
    names = list(system.engine.spools)
    unbalanced = {names[sp] for sp in system.exc_spool}
    driven = [name for name in names if name in unbalanced and (spool is None or name == spool)]
    out = np.zeros((len(rpms), len(nodes)))
    period = system.spool_period()  # reference revolutions, or None
    for i, rpm in enumerate(rpms):
        phasors = {}  # spool -> the y phasors of the nodes
        speeds = spool_speeds(system.engine, float(rpm), system.case.speed_ratio)
        C = C0 + a.gyroscopic(speeds)
        Ks = K
        if system.engine.linear_bearings:
            K_lb, C_lb = linear_bearing_matrices(a, speeds)
            Ks, C = K + K_lb - K_built, C + C_lb - C_built
        for name in driven:
            w = speeds[name]
            X = np.linalg.solve(Ks - w * w * a.M + 1j * w * C, unbalance_load(system, name, w))
            phasors[name] = X[iy]
        omegas = np.array([speeds[name] for name in phasors])
        out[i] = two_frequency_peak_to_peak(np.array(list(phasors.values())), omegas,
                                            period, float(rpm) * RPM) if phasors else 0.0
    return out


#: samples per period of the fastest component (the peak read to (1 - cos(pi / n)): 8e-5)
PP_SAMPLES = 256
#: reference revolutions sampled when the spools have no common period within reach
PP_REVOLUTIONS_WITHOUT_PERIOD = 200


def two_frequency_peak_to_peak(phasors: np.ndarray, omegas: np.ndarray, period, reference_omega: float) -> np.ndarray:
    """Peak-to-peak of ``y(t) = sum_s Re(phasors[s] exp(i omegas[s] t))`` per column (m): over
    the common period (``period`` reference revolutions; None: ``PP_REVOLUTIONS_WITHOUT_PERIOD``
    of them, a bound from below), ``PP_SAMPLES`` samples per period of the fastest component.
    One component: ``2 |Y|`` exactly."""
    phasors = np.atleast_2d(phasors)
    if len(omegas) == 1:
        return 2.0 * np.abs(phasors[0])
    revolutions = float(period) if period is not None else PP_REVOLUTIONS_WITHOUT_PERIOD
    span = revolutions * 2.0 * np.pi / reference_omega
    n = int(np.ceil(PP_SAMPLES * span * np.max(np.abs(omegas)) / (2.0 * np.pi))) + 1
    t = np.linspace(0.0, span, n)
    y = np.real(np.exp(1j * np.outer(t, omegas)) @ phasors)
    return y.max(axis=0) - y.min(axis=0)


def first_peak(speeds: np.ndarray, y: np.ndarray, fraction: float = 0.5) -> float:
    """Speed of the first local maximum of ``y`` that reaches ``fraction`` of its largest value,
    refined by a parabola through the three grid points around it (in ``log y``)."""
    y = np.asarray(y, float)
    top = np.nanmax(y)
    for i in range(1, len(y) - 1):
        if y[i] > y[i - 1] and y[i] >= y[i + 1] and y[i] >= fraction * top:
            la, lb, lc = np.log(y[i - 1:i + 2])
            den = la - 2.0 * lb + lc
            off = 0.5 * (la - lc) / den if den < 0 else 0.0
            return float(speeds[i] + np.clip(off, -1.0, 1.0) * (speeds[i + 1] - speeds[i]))
    return float(speeds[int(np.nanargmax(y))])
