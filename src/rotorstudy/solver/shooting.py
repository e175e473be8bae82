"""Periodic orbits by shooting, and their Floquet multipliers.

A periodic steady state of period ``T`` is a fixed point of the flow map over
one period, ``Phi_T(x) = x``, with ``x`` the full state (displacements and
velocities) at a Poincare section. :func:`periodic_orbit` solves
``Phi_T(x) - x = 0`` by Newton's method with the linear systems solved by
GMRES, matrix-free: the product of the monodromy matrix ``M = dPhi_T/dx`` with
a vector is a directional difference of two integrations over one period.
:func:`floquet_multipliers` gives the eigenvalues of ``M`` of largest modulus
(ARPACK on the same products): the orbit is stable when all of them lie inside
the unit circle; a real multiplier through +1 marks a fold, through -1 a period
doubling, a complex pair a Neimark-Sacker bifurcation.

Both work on any flow map ``x -> Phi_T(x)`` (a NumPy function), scaled by a
vector of typical magnitudes so that displacements (m) and velocities (m/s)
weigh alike; :func:`engine_flow` is the flow map of an engine over its forcing
period, integrated with the study's generalized-alpha step.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.linalg import LinearOperator, eigs, gmres


@dataclass
class PeriodicOrbit:
    """A fixed point of a flow map over one period.

    ``x`` the state at the section; ``residual`` ``max |Phi_T(x) - x|`` in
    units of ``scale`` (relative when ``scale`` is the response's size);
    ``flow_evaluations`` the integrations over one period it took.
    """

    x: np.ndarray
    residual: float
    converged: bool
    newton_iterations: int
    flow_evaluations: int
    history: list = field(default_factory=list)


class _Counted:
    """A flow map in scaled coordinates ``z = x / scale`` that counts its evaluations."""

    def __init__(self, flow, scale):
        self.flow = flow
        self.scale = np.asarray(scale, float)
        self.calls = 0

    def __call__(self, z):
        self.calls += 1
        return self.flow(z * self.scale) / self.scale


def _monodromy_operator(phi, z, phi_z, fd_step):
    """``v -> dPhi/dz v`` by a one-sided difference of step ``fd_step`` (scaled units) along ``v``
    (the monodromy matrix for a flow map; any map ``phi`` of ``z`` with ``phi_z = phi(z)``)."""
    n_out, n_in = len(phi_z), len(z)

    def matvec(v):
        v = np.asarray(v, float).ravel()
        nv = np.linalg.norm(v)
        if nv == 0.0:
            return np.zeros(n_out)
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


def periodic_orbit(flow, x0, scale, tol=1e-6, max_newton=15, fd_step=1e-6, gmres_rtol=1e-3,
                   max_krylov=80) -> PeriodicOrbit:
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
    tol : float
        Converged when ``max |Phi_T(x) - x| / scale <= tol``.
    fd_step : float
        Length (scaled units) of the directional differences.
    gmres_rtol, max_krylov :
        Relative tolerance and largest Krylov space of each linear solve.

    Returns
    -------
    PeriodicOrbit
        With the number of Newton updates and of flow evaluations. Each update is
        damped (halved, up to 6 times) until the residual falls.
    """
    phi = _Counted(flow, scale)

    def evaluate(zz):
        phi_zz = phi(zz)
        return phi_zz, float(np.max(np.abs(phi_zz - zz)))

    z = np.asarray(x0, float) / phi.scale
    phi_z, res = evaluate(z)
    history = [res]
    it = 0
    while res > tol and it < max_newton:
        dz, _ = newton_update(phi, z, phi_z, fd_step, gmres_rtol, max_krylov)
        z, phi_z, res = _damped_update(evaluate, z, dz, res)
        history.append(res)
        it += 1
    return PeriodicOrbit(x=z * phi.scale, residual=res, converged=res <= tol, newton_iterations=it,
                         flow_evaluations=phi.calls, history=history)


def floquet_multipliers(flow, x, scale, k=6, fd_step=1e-6, tol=1e-6) -> np.ndarray:
    """The ``k`` Floquet multipliers of largest modulus of the periodic orbit through ``x``
    (eigenvalues of the monodromy matrix, matrix-free ARPACK), largest modulus first."""
    phi = _Counted(flow, scale)
    z = np.asarray(x, float) / phi.scale
    M = _monodromy_operator(phi, z, phi(z), fd_step)
    n = len(z)
    if k >= n - 1:  # ARPACK needs k < n - 1: build the matrix column by column instead
        dense = np.column_stack([M.matvec(e) for e in np.eye(n)])
        mu = np.linalg.eigvals(dense)
    else:
        mu = eigs(M, k=k, which="LM", tol=tol, return_eigenvectors=False, v0=np.ones(n) / np.sqrt(n))
    return mu[np.argsort(-np.abs(mu))]


def stability(multipliers, margin=1e-3) -> str:
    """``stable`` if every multiplier is inside the unit circle by ``margin``, ``unstable`` if
    one is outside by it, else ``marginal``."""
    m = float(np.max(np.abs(multipliers)))
    return "stable" if m < 1.0 - margin else ("unstable" if m > 1.0 + margin else "marginal")


def forcing_period_steps(system) -> int:
    """Time steps of one forcing period of ``system`` (ValueError if it has none, or if it is
    not a whole number of steps)."""
    t_f = system.forcing_period()
    if t_f is None:
        raise ValueError(f"{system.describe()}: the forcing has no common period; a periodic orbit does not exist")
    steps = float(t_f) * system.steps_per_revolution
    if abs(steps - round(steps)) > 1e-9:
        raise ValueError(f"{system.describe()}: a forcing period of {t_f} revolutions is not a whole number of "
                         f"steps at {system.steps_per_revolution} per revolution")
    return int(round(steps))


def _section_state(system, x, angles):
    """The integrator's state at a section: ``x = (q, v)``, the spools at ``angles``, and the
    acceleration of the equation of motion there."""
    from .simulate import State

    n = system.n
    q, v = x[:n].copy(), x[n:].copy()
    return State(0.0, q, v, system.acceleration(q, v, angles), np.asarray(angles, float).copy())


def engine_flow(system, angles, newton_tol=1e-13):
    """The flow map of ``system`` over its forcing period from a section where the spools are
    at ``angles`` (rad): ``x = (q, v) -> (q, v)`` one forcing period later, integrated with the
    study's generalized-alpha step from the consistent acceleration.

    Returns ``(flow, steps)``; the Newton tolerance of the link solve is tightened to
    ``newton_tol`` (m) inside ``flow`` so that its differences are not the solver's noise.
    """
    from .simulate import advance

    steps = forcing_period_steps(system)
    angles = np.asarray(angles, float).copy()

    def flow(x):
        st = _section_state(system, x, angles)
        advance(system, st, steps, newton_tol=newton_tol)
        return np.concatenate([st.q, st.v])

    return flow, steps


def engine_flow_at(case, angles, engine=None, newton_tol=1e-13):
    """``flow_at(x, rpm)``: :func:`engine_flow` of the case at any reference speed, for
    :func:`arclength_orbits` (systems are built once per speed met, sharing the speed-independent
    parts; the last few are kept)."""
    from .system import build_system

    cache: dict = {}

    def flow_at(x, rpm):
        key = float(rpm)
        if key not in cache:
            like = next(iter(cache.values()))[0] if cache else None
            system = build_system(case, key, engine=engine, like=like)
            if len(cache) >= 8:
                cache.pop(next(iter(cache)))
            cache[key] = (system, engine_flow(system, angles, newton_tol)[0])
        return cache[key][1](x)

    return flow_at


def orbit_record(system, angles, x, dofs, velocities: bool = False):
    """The displacements ``dofs`` (``(node, direction)`` pairs) at every step of one forcing
    period of the orbit through ``x`` at the section where the spools are at ``angles``:
    shape (steps, len(dofs)); with ``velocities``, ``(q, v)``."""
    from .simulate import advance

    q, v, *_ = advance(system, _section_state(system, x, angles), forcing_period_steps(system), dofs)
    return (q, v) if velocities else q


def bifurcation_type(multipliers) -> str:
    """The kind of stability change a multiplier of largest modulus at (or just past) the unit
    circle marks: ``fold`` (real, +1), ``period-doubling`` (real, -1) or ``Neimark-Sacker``
    (a complex pair)."""
    mu = multipliers[int(np.argmax(np.abs(multipliers)))]
    if abs(mu.imag) > 1e-6 * abs(mu):
        return "Neimark-Sacker"
    return "fold" if mu.real > 0 else "period-doubling"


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


def engine_orbit_at(case, angles, tol=1e-8, k=6, engine=None):
    """``orbit_at(rpm, x_guess) -> (x, multipliers)`` for :func:`locate_stability_change`: the
    engine's periodic orbit at ``rpm`` through the section where the spools are at ``angles``."""
    shoot = engine_shooter(case, angles, tol=tol, k=k, engine=engine)

    def orbit_at(rpm, x_guess):
        orbit, mu = shoot(rpm, x_guess)
        if not orbit.converged:
            raise ValueError(f"{case.name} at {rpm:g} rpm: shooting did not converge (residual {orbit.residual:.3g})")
        return orbit.x, mu

    return orbit_at


@dataclass
class BranchPoint:
    """One orbit of a branch: the parameter, the orbit (``None`` where shooting failed), its
    multipliers of largest modulus and the shooting's residual and cost."""

    parameter: float
    x: np.ndarray | None
    multipliers: np.ndarray
    converged: bool
    residual: float
    flow_evaluations: int


def continue_orbits(shoot, parameters, x0) -> list:
    """Natural-parameter continuation: the orbit at each parameter in turn, each shot from the
    last converged one (``x0`` for the first). ``shoot(p, guess) -> (PeriodicOrbit, multipliers)``.

    A fold, where the branch turns back, is where this stops converging; :func:`arclength_orbits`
    passes it.
    """
    out, guess = [], np.asarray(x0, float)
    for p in parameters:
        orbit, mu = shoot(float(p), guess)
        out.append(BranchPoint(float(p), orbit.x if orbit.converged else None, mu, orbit.converged,
                               orbit.residual, orbit.flow_evaluations))
        if orbit.converged:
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


def arclength_orbits(flow_at, x0, p0, scale, p_scale, p_range, ds=0.5, ds_max=2.0, max_points=200, tol=1e-8,
                     k=6, fd_step=1e-6, gmres_rtol=1e-3, max_newton=8):
    """Pseudo-arclength continuation of the periodic orbits of ``flow_at(x, p)`` (the state one
    period later at parameter ``p``) from an orbit near ``x0`` at ``p0``, until the parameter leaves
    ``p_range`` or ``max_points`` orbits are found.

    The unknowns are the scaled state and parameter ``y = (x / scale, p / p_scale)``; each new
    orbit is predicted along the secant of the last two, ``ds`` further on (scaled arclength),
    and corrected by Newton-GMRES on the shooting equations plus the arclength condition, so
    that the branch is followed through folds, where the parameter turns back, and along its
    unstable parts. The step grows by 1.3 after an easy correction (at most ``ds_max``) and is
    halved after a failed one. The first step is natural in the parameter (towards larger ``p``).

    Returns
    -------
    (points, folds)
        ``points``: :class:`BranchPoint` along the branch in arclength order; ``folds``: the
        parameters where the branch turns (the parameter component of the secant changes sign),
        each the vertex of the parabola through the three orbits around it.
    """
    first = periodic_orbit(lambda x: flow_at(x, p0), x0, scale, tol=tol, fd_step=fd_step, gmres_rtol=gmres_rtol)
    if not first.converged:
        raise ValueError(f"shooting did not converge at the start p = {p0:g} (residual {first.residual:.3g})")
    p1 = p0 + ds * p_scale * 0.5
    second = periodic_orbit(lambda x: flow_at(x, p1), first.x, scale, tol=tol, fd_step=fd_step,
                            gmres_rtol=gmres_rtol)
    if not second.converged:
        raise ValueError(f"shooting did not converge at p = {p1:g} (residual {second.residual:.3g})")
    ys = [np.concatenate([first.x / scale, [p0 / p_scale]]), np.concatenate([second.x / scale, [p1 / p_scale]])]

    def point(y, residual):
        p = float(y[-1] * p_scale)
        x = y[:-1] * scale
        mu = floquet_multipliers(lambda xx: flow_at(xx, p), x, scale, k=k, fd_step=fd_step)
        return BranchPoint(p, x, mu, True, residual, 0)

    points = [point(ys[0], first.residual), point(ys[1], second.residual)]
    step = ds
    while len(points) < max_points:
        secant = ys[-1] - ys[-2]
        tangent = secant / np.linalg.norm(secant)
        y_pred = ys[-1] + step * tangent
        ok, iters, y, res = _arclength_corrector(flow_at, y_pred, p_scale, scale, tangent, y_pred, tol, fd_step,
                                                 gmres_rtol, max_newton)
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


def stability_changes(points, orbit_at, tol) -> list:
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


def engine_shooter(case, angles, tol=1e-8, k=6, engine=None):
    """``shoot(rpm, guess) -> (PeriodicOrbit, multipliers)`` of the engine through the section
    where the spools are at ``angles`` (multipliers NaN where shooting failed)."""
    from .system import build_system

    cache = {}

    def shoot(rpm, guess):
        system = build_system(case, float(rpm), engine=engine, like=cache.get("system"))
        cache["system"] = system
        flow, _ = engine_flow(system, angles)
        scale = engine_scale(system, guess)
        orbit = periodic_orbit(flow, guess, scale, tol=tol)
        mu = floquet_multipliers(flow, orbit.x, scale, k=k) if orbit.converged else np.full(k, np.nan + 0j)
        return orbit, mu

    return shoot


def engine_scale(system, x) -> np.ndarray:
    """A scale for engine states: the largest displacement magnitude of ``x`` for every
    displacement, and that over the reference spool's angular speed for every velocity."""
    n = system.n
    d = max(float(np.max(np.abs(x[:n]))), 1e-12)
    return np.concatenate([np.full(n, d), np.full(n, d * system.reference_omega)])


__all__ = ["PeriodicOrbit", "BranchPoint", "periodic_orbit", "floquet_multipliers", "stability", "bifurcation_type",
           "locate_stability_change", "continue_orbits", "arclength_orbits", "stability_changes", "engine_flow",
           "engine_flow_at", "engine_shooter", "engine_orbit_at", "engine_scale", "forcing_period_steps", "orbit_record", "newton_update"]
