"""The engine as a periodic-orbit problem (:mod:`rotorstudy.orbits`): its flow map over the
forcing period from a Poincare section, integrated with the study's generalized-alpha step, and
a scale for its states."""
from __future__ import annotations

import numpy as np

from ..orbits import OrbitProblem
from .simulate import State, advance
from .system import build_system

#: the link solve's tolerance inside a flow map, m: its differences must not be the solver's noise
FLOW_NEWTON_TOL = 1e-13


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


def section_state(system, x, angles) -> State:
    """The integrator's state at a section: ``x = (q, v)``, the spools at ``angles``, and the
    acceleration of the equation of motion there."""
    n = system.n
    q, v = x[:n].copy(), x[n:].copy()
    return State(0.0, q, v, system.acceleration(q, v, angles), np.asarray(angles, float).copy())


def engine_flow(system, angles, newton_tol: float = FLOW_NEWTON_TOL):
    """The flow map of ``system`` over its forcing period from a section where the spools are
    at ``angles`` (rad): ``x = (q, v) -> (q, v)`` one forcing period later, from the consistent
    acceleration, with the link solve's tolerance tightened to ``newton_tol`` (m).

    Returns ``(flow, steps)``.
    """
    steps = forcing_period_steps(system)
    angles = np.asarray(angles, float).copy()

    def flow(x):
        st = section_state(system, x, angles)
        advance(system, st, steps, newton_tol=newton_tol)
        return np.concatenate([st.q, st.v])

    return flow, steps


def engine_flow_jvp(system, angles, newton_tol: float = FLOW_NEWTON_TOL):
    """The flow map of :func:`engine_flow` with its exact derivative (:mod:`.tangent`):
    ``jvp(x, dX) -> (Phi(x), dX dPhi/dx^T)`` for the rows of ``dX`` (k, 2n), the tangent of the
    consistent acceleration at the section included; one run carries all k vectors."""
    steps = forcing_period_steps(system)
    angles = np.asarray(angles, float).copy()
    n = system.n

    def jvp(x, dX):
        dX = np.atleast_2d(np.asarray(dX, float))
        st = section_state(system, x, angles)
        dq, dv = dX[:, :n].copy(), dX[:, n:].copy()
        da = np.atleast_2d(system.acceleration_tangent(st.q, st.v, angles, dq, dv))
        advance(system, st, steps, newton_tol=newton_tol, tangent=(dq, dv, da))
        return np.concatenate([st.q, st.v]), np.hstack([dq, dv])

    return jvp


def engine_scale(system, x) -> np.ndarray:
    """A scale for engine states: the largest displacement magnitude of ``x`` for every
    displacement, and that times the reference spool's angular speed for every velocity."""
    n = system.n
    d = max(float(np.max(np.abs(x[:n]))), 1e-12)
    return np.concatenate([np.full(n, d), np.full(n, d * system.reference_omega)])


def engine_problem(case, angles, engine=None, newton_tol: float = FLOW_NEWTON_TOL, keep: int = 8) -> OrbitProblem:
    """The periodic orbits of ``case`` along the reference speed (rpm) through the section where
    the spools are at ``angles``: an :class:`~rotorstudy.orbits.OrbitProblem` whose flow, its
    exact tangent (:func:`engine_flow_jvp`) and scale build the system at each speed met
    (sharing the speed-independent parts; the last ``keep`` are kept)."""
    cache: dict = {}

    def system_at(rpm):
        key = float(rpm)
        if key not in cache:
            like = next(reversed(cache.values()))[0] if cache else None
            system = build_system(case, key, engine=engine, like=like)
            if len(cache) >= keep:
                cache.pop(next(iter(cache)))
            cache[key] = (system, engine_flow(system, angles, newton_tol)[0], engine_flow_jvp(system, angles, newton_tol))
        return cache[key]

    return OrbitProblem(flow_at=lambda x, rpm: system_at(rpm)[1](x),
                        scale_at=lambda x, rpm: engine_scale(system_at(rpm)[0], x),
                        tangent_at=lambda x, V, rpm: system_at(rpm)[2](x, V))


def orbit_record(system, angles, x, dofs, velocities: bool = False):
    """The displacements ``dofs`` (``(node, direction)`` pairs) at every step of one forcing
    period of the orbit through ``x`` at the section where the spools are at ``angles``:
    shape (steps, len(dofs)); with ``velocities``, ``(q, v)``."""
    run = advance(system, section_state(system, x, angles), forcing_period_steps(system), dofs)
    return (run.rec_q, run.rec_v) if velocities else run.rec_q


__all__ = ["engine_problem", "engine_flow", "engine_flow_jvp", "engine_scale", "forcing_period_steps", "orbit_record", "section_state",
           "FLOW_NEWTON_TOL"]
