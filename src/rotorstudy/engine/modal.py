"""Linear analysis: natural frequencies, damping ratios, mode shapes, Campbell diagram."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .assembly import Assembly, add_link_matrices, linear_bearing_matrices

from .kinematics import RPM, spool_speeds  # noqa: F401  (re-exported: modal analyses take spool speeds)


@dataclass
class Modes:
    """Modes of the linearised engine at one set of spool speeds.

    Attributes
    ----------
    frequency_hz : ndarray
        Natural frequency ``|lambda| / 2 pi`` of each oscillatory mode, Hz, ascending.
    damped_hz : ndarray
        Damped frequency ``Im(lambda) / 2 pi``, Hz.
    damping_ratio : ndarray
        ``-Re(lambda) / |lambda|``.
    shapes : ndarray
        Complex displacement mode shapes, one column per mode (DOF order of the assembly).
    whirl : list of str
        ``"forward"`` or ``"backward"`` (or ``"planar"``) per mode, from the
        orbit of the node with the largest motion; ``"standstill"`` when no
        spool turns (the x/y pairs are then degenerate and have no sense).
    """

    frequency_hz: np.ndarray
    damped_hz: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray
    whirl: list
    #: per mode, the largest displacement a unit forward-whirling load on each spool's nodes
    #: puts into it, relative to the largest mode's: ``{spool: ndarray}`` (see
    #: :func:`spool_participation`; empty unless ``modal_analysis(participation=True)``)
    participation: dict = field(default_factory=dict)

    @property
    def log_dec(self) -> np.ndarray:
        """Logarithmic decrement ``2 pi zeta / sqrt(1 - zeta^2)`` per mode (ROSS's convention)."""
        z = np.clip(self.damping_ratio, -0.999999, 0.999999)
        return 2.0 * np.pi * z / np.sqrt(1.0 - z * z)

    def distinct(self, rtol: float = 1e-7) -> np.ndarray:
        """Natural frequencies with repeated ones (e.g. x/y pairs at standstill) listed once."""
        out: list[float] = []
        for f in self.frequency_hz:
            if not out or abs(f - out[-1]) > rtol * max(abs(f), 1.0):
                out.append(float(f))
        return np.array(out)


def _whirl_direction(shape: np.ndarray, assembly: Assembly) -> str:
    keys = assembly.dofs.keys
    best, best_amp = "planar", 0.0
    ix = {k: i for i, k in enumerate(keys)}
    nodes = sorted({k[0] for k in keys})
    for node in nodes:
        X = shape[ix[(node, "x")]]
        Y = shape[ix[(node, "y")]]
        amp = abs(X) ** 2 + abs(Y) ** 2
        if amp > best_amp:
            best_amp = amp
            s = np.imag(X * np.conj(Y)) / max(amp, 1e-300)
            best = "forward" if s > 1e-3 else ("backward" if s < -1e-3 else "planar")
    return best


def sfd_matrices(assembly: Assembly) -> tuple:
    """``(K, C)`` (N/m, N s/m) of the engine's squeeze-film dampers linearised about the centred
    ring: no stiffness (a pi film carries no static load) and the short-bearing pi-film damping
    ``c = (pi / 2) mu R L^3 / C^3`` in x and y between each ring and its housing (the kind's own
    tangent, :func:`rotorstudy.forces.kinds.sfd.linearised`, at zero eccentricity)."""
    from ..forces.kinds import sfd as sfd_kind

    n = assembly.dofs.n
    K, C = np.zeros((n, n)), np.zeros((n, n))
    for link in assembly.engine.sfds:
        k, c = sfd_kind.linearised(sfd_kind.row(link, {}), np.zeros(2), np.zeros((2, 2)), np.zeros((2, 2)))
        add_link_matrices(assembly, K, C, link.ring, link.housing, k, c)
    return K, C


def forward_spool_load(assembly: Assembly, spool: str) -> np.ndarray:
    """A unit forward-whirling load on every node of ``spool``'s components, each in proportion to
    the node's translational mass (an unbalance of one eccentricity along the whole spool):
    ``F_x = m``, ``F_y = -i m`` (complex, full DOFs)."""
    F = np.zeros(assembly.dofs.n, complex)
    for comp in assembly.engine.components:
        if comp.spool != spool:
            continue
        for node in comp.nodes:
            ix, iy = assembly.translation_pair(node)
            F[ix] += assembly.M[ix, ix]
            F[iy] += -1j * assembly.M[iy, iy]
    return F


def spool_participation(lam, left, right, M: np.ndarray, loads: dict) -> dict:
    """For each ``spool -> load`` (full DOFs), the largest displacement entry of each mode's term
    ``right_k (left_k^H b) / (left_k^H right_k)`` of the load ``b = (0, M^-1 F)``, relative to the
    largest over the modes: zero for a mode the load cannot reach (a casing mode decoupled from
    the shaft, a backward mode of an axisymmetric rotor under a forward load)."""
    n = len(M)
    norm = np.einsum("ij,ij->j", left.conj(), right)
    out = {}
    for spool, F in loads.items():
        b = np.concatenate([np.zeros(n, complex), np.linalg.solve(M, F)])
        size = np.max(np.abs(right[:n] * ((left.conj().T @ b) / norm)), axis=0)
        out[spool] = size / (np.max(size) or 1.0)
    return out


def modal_analysis(assembly: Assembly, speeds: dict | None = None, damped: bool = True,
                   n_modes: int | None = None, sfds: bool = False, participation: bool = False) -> Modes:
    """Eigen-analysis of the linear model at given spool speeds.

    Parameters
    ----------
    assembly : Assembly
        Usually assembled with ``bearings_linear=True``; the engine's linear bearings are added
        at each one's spool speed (:func:`~rotorstudy.engine.assembly.linear_bearing_matrices`).
    speeds : dict, optional
        Spool spin speeds in rad/s (``{}`` or ``None``: standstill).
    damped : bool
        Include the damping matrix ``C``; the gyroscopic terms are always included.
    n_modes : int, optional
        Keep only the lowest ``n_modes`` oscillatory modes.
    sfds : bool
        Add the squeeze-film dampers linearised about the centred ring (:func:`sfd_matrices`;
        only with ``damped``).
    participation : bool
        Fill :attr:`Modes.participation` (a left eigen-solve more).
    """
    K_lb, C_lb = linear_bearing_matrices(assembly, speeds)
    M, K = assembly.M, assembly.K + K_lb
    D = assembly.gyroscopic(speeds or {})
    if damped:
        D = D + assembly.C + C_lb
        if sfds:
            K_sfd, C_sfd = sfd_matrices(assembly)
            K, D = K + K_sfd, D + C_sfd
    n = M.shape[0]
    Minv_K = np.linalg.solve(M, K)
    Minv_D = np.linalg.solve(M, D)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_D]])
    if participation:
        lam, left, right = sla.eig(A, left=True, right=True)
    else:
        lam, right = sla.eig(A)
        left = right
    keep = lam.imag > 1e-6 * np.abs(lam)
    order = np.argsort(np.abs(lam[keep]))
    lam, left, right = lam[keep][order], left[:, keep][:, order], right[:, keep][:, order]
    if n_modes is not None:
        lam, left, right = lam[:n_modes], left[:, :n_modes], right[:, :n_modes]
    shares = {}
    if participation:
        shares = spool_participation(lam, left, right, M,
                                     {s: forward_spool_load(assembly, s) for s in assembly.engine.spools})
    vec = right[:n]
    wn = np.abs(lam)
    shapes = vec / np.max(np.abs(vec), axis=0)
    return Modes(
        frequency_hz=wn / (2 * np.pi),
        damped_hz=lam.imag / (2 * np.pi),
        damping_ratio=-lam.real / wn,
        shapes=shapes,
        whirl=[_whirl_direction(shapes[:, i], assembly) if any((speeds or {}).values()) else "standstill"
               for i in range(shapes.shape[1])],
        participation=shares,
    )


def undamped_frequencies(assembly: Assembly) -> np.ndarray:
    """Natural frequencies (Hz) of the undamped, non-spinning model, ascending (repeats kept);
    linear bearings at standstill included (their symmetric part: the undamped problem)."""
    K_lb, _ = linear_bearing_matrices(assembly)
    K = assembly.K + 0.5 * (K_lb + K_lb.T)
    w2 = sla.eigh(K, assembly.M, eigvals_only=True)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)


#: a crossing is a critical speed when the spool's forward load puts at least this share of the
#: most-driven mode's displacement into the crossed mode (:func:`spool_participation`); a mode
#: the load cannot reach comes out at rounding size, 1e-12 or less
DRIVEN_SHARE = 1e-4


@dataclass
class Campbell:
    """Natural frequencies against reference speed, and the critical speeds.

    ``critical`` lists the crossings of each spool's 1x line with a mode that the spool's
    unbalance drives (participation of at least :data:`DRIVEN_SHARE`); ``undriven`` the other
    crossings (a casing mode the shaft does not reach, a backward mode of an axisymmetric rotor).
    """

    rpm: np.ndarray
    frequency_hz: np.ndarray  # (n_speeds, n_modes)
    whirl: np.ndarray  # (n_speeds, n_modes) of str
    critical: list  # dicts: spool, mode, rpm, spool_rpm, frequency_hz, whirl, damping_ratio, participation
    undriven: list = field(default_factory=list)
    damping_ratio: np.ndarray | None = None  # (n_speeds, n_modes)


def campbell(assembly: Assembly, rpm: np.ndarray, n_modes: int = 8, speed_ratio: float | None = None,
             sfds: bool = False) -> Campbell:
    """Campbell diagram and the critical speeds where each spool's 1x line crosses a mode it drives.

    Modes are followed by frequency order at each speed. A crossing is where
    ``f_mode(speed) - speed_of_spool / 60`` changes sign, located by linear
    interpolation between grid speeds; it is a critical speed of the spool when the spool's
    forward load drives the mode at either grid speed (:data:`DRIVEN_SHARE`). ``sfds``: the
    squeeze-film dampers linearised about the centred ring (:func:`sfd_matrices`).
    """
    engine = assembly.engine
    freqs = np.zeros((len(rpm), n_modes))
    zeta = np.zeros((len(rpm), n_modes))
    whirl = np.empty((len(rpm), n_modes), dtype=object)
    shares = {s: np.zeros((len(rpm), n_modes)) for s in engine.spools}
    for i, r in enumerate(rpm):
        m = modal_analysis(assembly, spool_speeds(engine, r, speed_ratio), n_modes=n_modes, sfds=sfds,
                           participation=True)
        k = len(m.frequency_hz)
        freqs[i, :k], zeta[i, :k], whirl[i, :k] = m.frequency_hz, m.damping_ratio, m.whirl
        for s in engine.spools:
            shares[s][i, :k] = m.participation[s]
    ratios = {s: v / RPM for s, v in spool_speeds(engine, 1.0, speed_ratio).items()}
    critical, undriven = [], []
    for spool, ratio in ratios.items():
        line = rpm * ratio / 60.0
        for k in range(n_modes):
            d = freqs[:, k] - line
            for i in np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0]:
                t = d[i] / (d[i] - d[i + 1])
                r_c = rpm[i] + t * (rpm[i + 1] - rpm[i])
                share = float(max(shares[spool][i, k], shares[spool][i + 1, k]))
                row = dict(spool=spool, mode=k + 1, rpm=float(r_c), spool_rpm=float(r_c * ratio),
                           frequency_hz=float(r_c * ratio / 60.0), whirl=str(whirl[i, k]),
                           damping_ratio=float(zeta[i, k] + t * (zeta[i + 1, k] - zeta[i, k])), participation=share)
                (critical if share >= DRIVEN_SHARE else undriven).append(row)
    return Campbell(rpm=np.asarray(rpm, float), frequency_hz=freqs, whirl=whirl, critical=critical,
                    undriven=undriven, damping_ratio=zeta)


def default_max_rpm(assembly: Assembly, n_modes: int, speed_ratio: float | None = None,
                    margin: float = 1.25) -> float:
    """A Campbell diagram's top speed from the engine itself: the reference speed at which the
    slowest spool's 1x line reaches ``margin`` times the ``n_modes``-th natural frequency at
    standstill (repeats counted, as the diagram follows an x/y pair as two modes at speed), rounded
    up to 100 rpm: every spool's line passes every drawn mode's standstill frequency (a forward
    mode that gyroscopic stiffening lifts faster than the speed may still never be crossed)."""
    f = undamped_frequencies(assembly)  # at standstill an x/y pair twice, as at speed
    f = f[f > 1e-3]  # a rigid-body mode (below a millihertz) is not one the diagram follows
    top = f[min(n_modes, len(f)) - 1]
    slowest = min(v / RPM for v in spool_speeds(assembly.engine, 1.0, speed_ratio).values())
    return float(np.ceil(margin * 60.0 * top / slowest / 100.0) * 100.0)
