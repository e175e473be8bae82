"""Periodic orbits of a flow map by shooting, their Floquet multipliers, continuation along a
parameter and the stability changes along a branch: the algorithms, apart from any engine.

A periodic steady state of period ``T`` is a fixed point of the flow map over one period,
``Phi_T(x) = x``, with ``x`` the full state at a Poincare section. :func:`periodic_orbit` solves
``Phi_T(x) - x = 0`` by Newton's method with the linear systems solved by GMRES, matrix-free: the
product of the monodromy matrix ``M = dPhi_T/dx`` with a vector is the problem's exact tangent
of the flow where it has one, else a directional difference of two integrations over one
period. :func:`floquet_multipliers` gives the eigenvalues of ``M`` of largest modulus (ARPACK on
the same products): the orbit is stable when all of them lie inside the unit circle; a real
multiplier through +1 marks a fold, through -1 a period doubling, a complex pair a Neimark-Sacker
bifurcation.

The problem is an :class:`OrbitProblem` (the flow over one period at a parameter, and a scale of
the state, so that displacements and velocities weigh alike); the algorithms take their options
typed and checked once (:class:`ShootingOptions`, :class:`ContinuationOptions`), and
:func:`continuation` runs natural-parameter or pseudo-arclength continuation behind one
interface, returning a :class:`Branch` (its points, its folds, its stability changes). The
engine's problem is :func:`rotorstudy.solver.engine_orbits.engine_problem`. NumPy and SciPy only.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.sparse.linalg import LinearOperator, eigs, gmres


def _positive(owner, name, value, integer=False):
    if integer and (int(value) != value or value < 1):
        raise ValueError(f"{owner}.{name}: {value!r}; allowed: a whole number >= 1")
    if not value > 0:
        raise ValueError(f"{owner}.{name}: {value!r}; allowed: a number > 0")


MONODROMY_PRODUCTS = ("tangent", "differences")


@dataclass(frozen=True)
class ShootingOptions:
    """How an orbit is shot and its multipliers computed (checked once, here).

    Parameters
    ----------
    tol : float
        Converged when ``max |Phi_T(x) - x| / scale <= tol``.
    max_newton : int
        Newton updates at most.
    fd_step : float
        Length (scaled units) of the directional differences.
    gmres_rtol, max_krylov : float, int
        Relative tolerance and largest Krylov space of each linear solve.
    multipliers : int
        Floquet multipliers computed (of largest modulus).
    eig_tol : float
        ARPACK's tolerance on them.
    monodromy : str
        How the products with the monodromy matrix are taken: ``differences`` (directional
        differences of step ``fd_step``; one flow a product) or ``tangent`` (the problem's exact
        tangent of the flow where it has one, else differences; the default: exact, where on
        the engine's nonlinear supports differences do not converge; the products at one base
        point replay the tangent along the flow already run, 0.8-1.0 times as fast as
        differences there, ``make benchmark``).
    stall_updates : int or None
        Stop early, not converged, when the residual has not halved over this many Newton
        updates in a row (a map with no fixed point near the start, such as a chaotic flow,
        would otherwise take every update and its halvings); None: never.
    """

    tol: float = 1e-8
    max_newton: int = 15
    fd_step: float = 1e-6
    gmres_rtol: float = 1e-3
    max_krylov: int = 80
    multipliers: int = 6
    eig_tol: float = 1e-6
    monodromy: str = "tangent"
    stall_updates: int | None = None

    def __post_init__(self):
        if self.monodromy not in MONODROMY_PRODUCTS:
            raise ValueError(f"ShootingOptions.monodromy: {self.monodromy!r}; allowed: {', '.join(MONODROMY_PRODUCTS)}")
        for name in ("tol", "fd_step", "gmres_rtol", "eig_tol"):
            _positive("ShootingOptions", name, getattr(self, name))
        for name in ("max_newton", "max_krylov", "multipliers"):
            _positive("ShootingOptions", name, getattr(self, name), integer=True)
        if self.stall_updates is not None:
            _positive("ShootingOptions", "stall_updates", self.stall_updates, integer=True)


CONTINUATION_METHODS = ("natural", "arclength")


@dataclass(frozen=True)
class ContinuationOptions:
    """How a branch is followed along the parameter (checked once, here).

    Parameters
    ----------
    method : str
        ``natural`` (the orbit at each parameter of a grid, each from the last; stops converging
        at a fold) or ``arclength`` (pseudo-arclength: passes folds and follows unstable parts).
    locate, locate_tol : bool, float
        Whether the stability changes between points are located, by bisection to
        ``locate_tol`` (parameter units).
    p_scale, ds, ds_max, max_points, corrector_newton :
        Arclength only: the parameter's scale against the scaled state, the first and largest
        step (scaled arclength), the most points, the corrector's Newton updates.
    shooting : ShootingOptions
        For every orbit and its multipliers.
    """

    method: str = "natural"
    locate: bool = True
    locate_tol: float = 10.0
    p_scale: float = 1.0
    ds: float = 0.5
    ds_max: float = 2.0
    max_points: int = 200
    corrector_newton: int = 8
    shooting: ShootingOptions = field(default_factory=ShootingOptions)

    def __post_init__(self):
        if self.method not in CONTINUATION_METHODS:
            raise ValueError(f"ContinuationOptions.method: {self.method!r}; allowed: {', '.join(CONTINUATION_METHODS)}")
        for name in ("locate_tol", "p_scale", "ds", "ds_max"):
            _positive("ContinuationOptions", name, getattr(self, name))
        for name in ("max_points", "corrector_newton"):
            _positive("ContinuationOptions", name, getattr(self, name), integer=True)


@dataclass(frozen=True)
class OrbitProblem:
    """Periodic orbits of a flow map along a parameter, apart from how they are found.

    ``flow_at(x, p)``: the state one period after ``x`` at parameter ``p``; ``scale_at(x, p)``:
    typical magnitudes of the state's components near ``x`` (the residuals and steps are
    measured in these units); ``tangent_at(x, V, p)``, if the flow has an exact derivative:
    ``(Phi(x), V dPhi/dx^T)`` for the rows of ``V``; ``restart_at(p)``, if the problem can
    start a search of its own at ``p`` (for instance from a settled time integration):
    ``(x, note)``, with ``x`` a start for shooting or None where the problem knows that no
    periodic orbit attracts (``note`` says why; natural continuation asks it at every parameter
    and records it). A flow may return NaN for a state it cannot integrate (a trial point
    outside the physics): shooting then halves its update.
    """

    flow_at: Callable
    scale_at: Callable
    tangent_at: Callable | None = None
    restart_at: Callable | None = None

    def flow(self, p: float):
        """The flow map at parameter ``p``."""
        return lambda x: self.flow_at(x, p)

    def tangent(self, p: float):
        """The flow's exact tangent at parameter ``p`` (``(x, V) -> (Phi(x), V dPhi/dx^T)``), or None."""
        return None if self.tangent_at is None else (lambda x, V: self.tangent_at(x, V, p))


@dataclass
class PeriodicOrbit:
    """A fixed point of a flow map over one period.

    ``x`` the state at the section; ``residual`` ``max |Phi_T(x) - x|`` in
    units of ``scale`` (relative when ``scale`` is the response's size);
    ``flow_evaluations`` the integrations over one period it took (the directional differences'
    included), ``tangent_products`` the products by the exact tangent.
    """

    x: np.ndarray
    residual: float
    converged: bool
    newton_iterations: int
    flow_evaluations: int
    history: list = field(default_factory=list)
    tangent_products: int = 0


class _Counted:
    """A flow map in scaled coordinates ``z = x / scale`` that counts its evaluations and its
    exact tangent's products, with its tangent if it has one."""

    def __init__(self, flow, scale, tangent=None):
        self.flow = flow
        self.scale = np.asarray(scale, float)
        self.tangent = tangent
        self.calls = 0
        self.products = 0

    def __call__(self, z):
        self.calls += 1
        return self.flow(z * self.scale) / self.scale

    def jvp(self, z, v):
        """``dPhi/dz v`` by the exact tangent."""
        self.products += 1
        return self.tangent(z * self.scale, (v * self.scale)[None, :])[1][0] / self.scale


def _monodromy_operator(phi, z, phi_z, fd_step):
    """``v -> dPhi/dz v``: by ``phi``'s exact tangent if it has one, else by a one-sided
    difference of step ``fd_step`` (scaled units) along ``v`` (the monodromy matrix for a flow
    map; any map ``phi`` of ``z`` with ``phi_z = phi(z)``)."""
    n_out, n_in = len(phi_z), len(z)
    exact = getattr(phi, "tangent", None) is not None

    def matvec(v):
        v = np.asarray(v, float).ravel()
        nv = np.linalg.norm(v)
        if nv == 0.0:
            return np.zeros(n_out)
        if exact:
            return phi.jvp(z, v)
        e = fd_step / nv
        return (phi(z + e * v) - phi_z) / e

    return LinearOperator((n_out, n_in), matvec=matvec, dtype=float)


def _damped_update(evaluate, y, dy, norm, halvings=7):
    """The first of ``y + dy``, ``y + dy / 2``, ... (``halvings`` tries) whose residual norm falls
    below ``norm``, else the last one tried: ``(y, evaluation, norm)`` with ``evaluate(y) ->
    (evaluation, norm)``."""
    lam = 1.0
    for _ in range(halvings):
        y_try = y + lam * dy
        ev, norm_try = evaluate(y_try)
        if norm_try < norm:
            break
        lam *= 0.5
    return y_try, ev, norm_try


def newton_update(phi, z, phi_z, fd_step, gmres_rtol, max_krylov):
    """One Newton update of ``Phi(z) - z = 0``: solve ``(M - I) dz = -(Phi(z) - z)`` by GMRES.

    Returns ``(dz, info)`` with ``info`` GMRES's flag (0: converged to ``gmres_rtol``).
    """
    M = _monodromy_operator(phi, z, phi_z, fd_step)
    n = len(z)
    A = LinearOperator((n, n), matvec=lambda v: M.matvec(v) - np.asarray(v, float).ravel(), dtype=float)
    dz, info = gmres(A, -(phi_z - z), rtol=gmres_rtol, restart=min(max_krylov, n), maxiter=1)
    return dz, info


def periodic_orbit(flow, x0, scale, options: ShootingOptions = ShootingOptions(), tangent=None) -> PeriodicOrbit:
    """Solve ``flow(x) = x`` from ``x0`` by Newton-GMRES (see the module docstring).

    Parameters
    ----------
    flow : callable
        ``x -> Phi_T(x)``, the state one period later.
    x0 : ndarray
        Start (for instance the settled state of a time integration at the section).
    scale : ndarray
        Typical magnitude of each component; the residual and the steps are measured in
        these units.
    options : ShootingOptions
        Converged when ``max |Phi_T(x) - x| / scale <= options.tol``; the Newton updates, the
        directional differences and the linear solves as it says.
    tangent : callable, optional
        The flow's exact tangent, ``(x, V) -> (Phi(x), V dPhi/dx^T)``: with ``options.monodromy``
        tangent, the products with the monodromy matrix then need no difference step.

    Returns
    -------
    PeriodicOrbit
        With the number of Newton updates and of flow evaluations. Each update is
        damped (halved, up to 6 times) until the residual falls.
    """
    phi = _Counted(flow, scale, tangent if options.monodromy == "tangent" else None)

    def evaluate(zz):
        phi_zz = phi(zz)
        return phi_zz, float(np.max(np.abs(phi_zz - zz)))

    z = np.asarray(x0, float) / phi.scale
    phi_z, res = evaluate(z)
    history = [res]
    it = 0
    stall = options.stall_updates
    while res > options.tol and it < options.max_newton:
        dz, _ = newton_update(phi, z, phi_z, options.fd_step, options.gmres_rtol, options.max_krylov)
        z, phi_z, res = _damped_update(evaluate, z, dz, res)
        history.append(res)
        it += 1
        if stall is not None and it >= stall and res > 0.5 * history[-1 - stall]:
            break
    return PeriodicOrbit(x=z * phi.scale, residual=res, converged=res <= options.tol, newton_iterations=it,
                         flow_evaluations=phi.calls, history=history, tangent_products=phi.products)


def floquet_multipliers(flow, x, scale, options: ShootingOptions = ShootingOptions(), tangent=None) -> np.ndarray:
    """The ``options.multipliers`` Floquet multipliers of largest modulus of the periodic orbit
    through ``x`` (eigenvalues of the monodromy matrix, matrix-free ARPACK to
    ``options.eig_tol``; its products by ``tangent`` as :func:`periodic_orbit` says), largest
    modulus first."""
    k = options.multipliers
    phi = _Counted(flow, scale, tangent if options.monodromy == "tangent" else None)
    z = np.asarray(x, float) / phi.scale
    M = _monodromy_operator(phi, z, phi(z), options.fd_step)
    n = len(z)
    if k >= n - 1:  # ARPACK needs k < n - 1: build the matrix column by column instead
        dense = np.column_stack([M.matvec(e) for e in np.eye(n)])
        mu = np.linalg.eigvals(dense)
    else:
        mu = eigs(M, k=k, which="LM", tol=options.eig_tol, return_eigenvectors=False, v0=np.ones(n) / np.sqrt(n))
    return mu[np.argsort(-np.abs(mu))]


def stability(multipliers, margin=1e-3) -> str:
    """``stable`` if every multiplier is inside the unit circle by ``margin``, ``unstable`` if
    one is outside by it, else ``marginal``."""
    m = float(np.max(np.abs(multipliers)))
    return "stable" if m < 1.0 - margin else ("unstable" if m > 1.0 + margin else "marginal")


def bifurcation_type(multipliers) -> str:
    """The kind of stability change a multiplier of largest modulus at (or just past) the unit
    circle marks: ``fold`` (real, +1), ``period-doubling`` (real, -1) or ``Neimark-Sacker``
    (a complex pair)."""
    mu = multipliers[int(np.argmax(np.abs(multipliers)))]
    if abs(mu.imag) > 1e-6 * abs(mu):
        return "Neimark-Sacker"
    return "fold" if mu.real > 0 else "period-doubling"


def shoot(problem: OrbitProblem, p: float, guess, options: ShootingOptions = ShootingOptions()):
    """The orbit of ``problem`` at ``p`` from ``guess`` and its multipliers (NaN where shooting
    failed): ``(PeriodicOrbit, multipliers)``."""
    flow, tangent = problem.flow(float(p)), problem.tangent(float(p))
    scale = problem.scale_at(np.asarray(guess, float), float(p))
    orbit = periodic_orbit(flow, guess, scale, options, tangent)
    if orbit.converged:
        return orbit, floquet_multipliers(flow, orbit.x, scale, options, tangent)
    return orbit, np.full(options.multipliers, np.nan + 0j)


def orbit_at(problem: OrbitProblem, options: ShootingOptions = ShootingOptions(), name: str = "the problem"):
    """``orbit_at(p, x_guess) -> (x, multipliers)`` for :func:`locate_stability_change`, raising
    ValueError where shooting does not converge."""

    def at(p, x_guess):
        orbit, mu = shoot(problem, p, x_guess, options)
        if not orbit.converged:
            raise ValueError(f"{name} at {p:g}: shooting did not converge (residual {orbit.residual:.3g})")
        return orbit.x, mu

    return at


def locate_stability_change(orbit_at, lo, hi, tol, x_lo=None):
    """Bisect the parameter interval ``[lo, hi]``, where the largest Floquet multiplier crosses
    the unit circle, down to ``tol``; ``orbit_at(p, x_guess) -> (x, multipliers)`` shoots the
    orbit at parameter ``p`` from ``x_guess`` (the nearest orbit known).

    Returns a dict with ``parameter`` (the middle of the final interval), ``interval``,
    ``type`` (:func:`bifurcation_type` on the unstable side), and the multipliers on both sides.
    """
    x_lo, mu_lo = orbit_at(lo, x_lo)
    x_hi, mu_hi = orbit_at(hi, x_lo)
    g_lo, g_hi = np.abs(mu_lo).max() - 1.0, np.abs(mu_hi).max() - 1.0
    if g_lo * g_hi > 0:
        raise ValueError(f"no stability change between {lo} and {hi}: |mu|max - 1 = {g_lo:.3g}, {g_hi:.3g}")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        x_mid, mu_mid = orbit_at(mid, x_lo)
        g_mid = np.abs(mu_mid).max() - 1.0
        if g_mid * g_lo > 0:
            lo, x_lo, mu_lo, g_lo = mid, x_mid, mu_mid, g_mid
        else:
            hi, x_hi, mu_hi, g_hi = mid, x_mid, mu_mid, g_mid
    unstable = mu_hi if g_hi > 0 else mu_lo
    return dict(parameter=0.5 * (lo + hi), interval=(lo, hi), type=bifurcation_type(unstable),
                multipliers_low=mu_lo, multipliers_high=mu_hi)


@dataclass
class BranchPoint:
    """One orbit of a branch: the parameter, the orbit (``None`` where shooting failed), its
    multipliers of largest modulus and the shooting's residual and cost; ``restarted`` whether
    it was shot from the problem's own start (``restart_at``), not from the branch, and
    ``note`` what the problem said there."""

    parameter: float
    x: np.ndarray | None
    multipliers: np.ndarray
    converged: bool
    residual: float
    flow_evaluations: int
    restarted: bool = False
    note: str = ""
    tangent_products: int = 0


def _natural(problem, parameters, x0, options) -> list:
    """Natural-parameter continuation: the orbit at each parameter in turn, each shot from the
    last converged one (``x0`` for the first). A fold, where the branch turns back, is where
    this stops converging; the arclength method passes it. A problem with ``restart_at`` is
    asked at every parameter first: where it answers None (no periodic orbit attracts) the point
    keeps its note and nothing is shot; else its start is shot where the branch is lost (the orbit
    before did not converge: the branch's last orbit lies a parameter step or more away) or
    shooting from the branch fails."""
    out, guess, lost = [], np.asarray(x0, float), False
    nan_mu = np.full(options.shooting.multipliers, np.nan + 0j)
    for p in parameters:
        p = float(p)
        flows, products, orbit, mu, restarted, note, start = 0, 0, None, None, False, "", None
        if problem.restart_at is not None:
            start, note = problem.restart_at(p)
            if start is None:  # the problem says no orbit attracts here: nothing shot
                out.append(BranchPoint(p, None, nan_mu, False, float("nan"), 0, False, note, 0))
                lost = True
                continue
        if not (lost and start is not None):
            orbit, mu = shoot(problem, p, guess, options.shooting)
            flows, products = orbit.flow_evaluations, orbit.tangent_products
        if (orbit is None or not orbit.converged) and start is not None:
            orbit, mu = shoot(problem, p, start, options.shooting)
            flows, products, restarted = flows + orbit.flow_evaluations, products + orbit.tangent_products, True
        out.append(BranchPoint(p, orbit.x if orbit.converged else None, mu, orbit.converged, orbit.residual,
                               flows, restarted, note, products))
        lost = not orbit.converged
        if not lost:
            guess = orbit.x
    return out


def _arclength_corrector(flow_at, y, p_scale, scale, tangent, y_pred, tol, fd_step, gmres_rtol, max_newton):
    """Newton-GMRES on ``[Phi(z; p) - z, tangent . (y - y_pred)] = 0`` for ``y = (z, p / p_scale)``
    (scaled units) from ``y``: returns (converged, iterations, y, residual)."""
    n = len(y) - 1

    def phi(yy):
        return flow_at(yy[:n] * scale, yy[n] * p_scale) / scale

    def evaluate(yy):
        phi_yy = phi(yy)
        res = np.concatenate([phi_yy - yy[:n], [tangent @ (yy - y_pred)]])
        return (phi_yy, res), float(np.max(np.abs(res)))

    (phi_y, res), norm = evaluate(y)
    for it in range(max_newton):
        if norm <= tol:
            return True, it, y, norm
        D = _monodromy_operator(phi, y, phi_y, fd_step)  # n x (n + 1): along the state and the parameter

        def matvec(v, D=D):
            v = np.asarray(v, float).ravel()
            return np.concatenate([D.matvec(v) - v[:n], [tangent @ v]])

        J = LinearOperator((n + 1, n + 1), matvec=matvec, dtype=float)
        dy, _ = gmres(J, -res, rtol=gmres_rtol, restart=min(80, n + 1), maxiter=1)
        y, (phi_y, res), norm = _damped_update(evaluate, y, dy, norm)
    return norm <= tol, max_newton, y, norm


def _arclength(problem, x0, p0, p_range, options):
    """Pseudo-arclength continuation of the periodic orbits of ``problem`` from an orbit near
    ``x0`` at ``p0``, until the parameter leaves ``p_range`` or ``options.max_points`` orbits are
    found; the state's scale is the problem's at the start, the parameter's ``options.p_scale``.

    The unknowns are the scaled state and parameter ``y = (x / scale, p / p_scale)``; each new
    orbit is predicted along the secant of the last two, ``ds`` further on (scaled arclength),
    and corrected by Newton-GMRES on the shooting equations plus the arclength condition, so
    that the branch is followed through folds, where the parameter turns back, and along its
    unstable parts. The step grows by 1.3 after an easy correction (at most ``ds_max``) and is
    halved after a failed one. The first step is natural in the parameter (towards larger ``p``).

    Returns ``(points, folds)``: :class:`BranchPoint` along the branch in arclength order, and
    the parameters where the branch turns (the parameter component of the secant changes sign),
    each the vertex of the parabola through the three orbits around it.
    """
    sh, flow_at = options.shooting, problem.flow_at
    scale, p_scale = problem.scale_at(np.asarray(x0, float), p0), options.p_scale
    ds, ds_max = options.ds, options.ds_max
    first = periodic_orbit(lambda x: flow_at(x, p0), x0, scale, sh)
    if not first.converged:
        raise ValueError(f"shooting did not converge at the start p = {p0:g} (residual {first.residual:.3g})")
    p1 = p0 + ds * p_scale * 0.5
    second = periodic_orbit(lambda x: flow_at(x, p1), first.x, scale, sh)
    if not second.converged:
        raise ValueError(f"shooting did not converge at p = {p1:g} (residual {second.residual:.3g})")
    ys = [np.concatenate([first.x / scale, [p0 / p_scale]]), np.concatenate([second.x / scale, [p1 / p_scale]])]

    def point(y, residual):
        p = float(y[-1] * p_scale)
        x = y[:-1] * scale
        mu = floquet_multipliers(lambda xx: flow_at(xx, p), x, scale, sh)
        return BranchPoint(p, x, mu, True, residual, 0)

    points = [point(ys[0], first.residual), point(ys[1], second.residual)]
    step = ds
    while len(points) < options.max_points:
        secant = ys[-1] - ys[-2]
        tangent = secant / np.linalg.norm(secant)
        y_pred = ys[-1] + step * tangent
        ok, iters, y, res = _arclength_corrector(flow_at, y_pred, p_scale, scale, tangent, y_pred, sh.tol, sh.fd_step,
                                                 sh.gmres_rtol, options.corrector_newton)
        if not ok:
            step *= 0.5
            if step < 1e-3 * ds:
                break
            continue
        ys.append(y)
        points.append(point(y, res))
        if iters <= 3:
            step = min(step * 1.3, ds_max)
        p = y[-1] * p_scale
        if not p_range[0] <= p <= p_range[1]:
            break
    folds = []
    for i in range(1, len(ys) - 1):
        d0, d1 = ys[i][-1] - ys[i - 1][-1], ys[i + 1][-1] - ys[i][-1]
        if d0 * d1 < 0:
            # vertex of the parabola p(s) through the three points (s: arclength)
            s = np.array([0.0, np.linalg.norm(ys[i] - ys[i - 1]),
                          np.linalg.norm(ys[i] - ys[i - 1]) + np.linalg.norm(ys[i + 1] - ys[i])])
            c = np.polyfit(s, [ys[i - 1][-1], ys[i][-1], ys[i + 1][-1]], 2)
            folds.append(float(np.polyval(c, -c[1] / (2 * c[0])) * p_scale))
    return points, folds


def stability_changes(points, orbit_at, tol: float) -> list:
    """Every stability change between consecutive converged points of a branch, located by
    :func:`locate_stability_change` to ``tol`` (dicts as it returns). Where shooting fails
    inside the interval the change is kept unresolved: the interval is the points' own, the
    type that of the unstable side, and ``note`` says why."""
    found = []
    ok = [pt for pt in points if pt.converged]
    for a, b in zip(ok, ok[1:]):
        g_a, g_b = np.abs(a.multipliers).max() - 1.0, np.abs(b.multipliers).max() - 1.0
        if g_a * g_b >= 0:
            continue
        try:
            found.append(dict(locate_stability_change(orbit_at, a.parameter, b.parameter, tol, x_lo=a.x), note=""))
        except ValueError as exc:
            found.append(dict(parameter=0.5 * (a.parameter + b.parameter), interval=(a.parameter, b.parameter),
                              type=bifurcation_type(b.multipliers if g_b > 0 else a.multipliers),
                              multipliers_low=a.multipliers, multipliers_high=b.multipliers,
                              note=f"not located: {exc}"))
    return found


@dataclass
class Branch:
    """A branch of periodic orbits: its points in continuation order, the parameters where it
    turns (folds; arclength continuation only) and its stability changes, each located and typed
    (:func:`stability_changes`)."""

    points: list
    folds: list
    changes: list


def continuation(problem: OrbitProblem, x0, parameters, options: ContinuationOptions = ContinuationOptions(),
                 name: str = "the problem") -> Branch:
    """Follow the periodic orbits of ``problem`` from near ``x0`` at ``parameters[0]``.

    ``natural``: the orbit at every parameter of ``parameters`` in turn; ``arclength``: from
    ``parameters[0]`` until the parameter leaves ``[min(parameters), max(parameters)]``. Either
    way the stability changes between consecutive converged points are located to
    ``options.locate_tol`` and typed (unless ``options.locate`` is off).
    """
    parameters = np.asarray(parameters, float)
    if options.method == "natural":
        points, folds = _natural(problem, parameters, x0, options), []
    else:
        points, folds = _arclength(problem, x0, float(parameters[0]), (parameters.min(), parameters.max()), options)
    changes = (stability_changes(points, orbit_at(problem, options.shooting, name), options.locate_tol)
               if options.locate else [])
    return Branch(points, folds, changes)


__all__ = ["ShootingOptions", "ContinuationOptions", "OrbitProblem", "PeriodicOrbit", "BranchPoint", "Branch",
           "periodic_orbit", "floquet_multipliers", "stability", "bifurcation_type", "shoot", "orbit_at",
           "locate_stability_change", "stability_changes", "continuation", "newton_update"]
