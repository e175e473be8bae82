"""Stepping the kernel: :func:`advance` integrates a number of steps from a :class:`~.state.State`
(in place) by the scheme's compiled loop (:mod:`.generalized_alpha`), recording chosen DOFs and
counting the work; if asked, it carries tangent vectors along or keeps the run's link trajectory,
along which :func:`replay_tangent` carries tangent vectors later. A divergence raises a
:class:`~.system.SimulationError` naming the case, the speed and the time.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .generalized_alpha import (BOUND_EXCEEDED, NEWTON_FAILED, NONFINITE, OK, SFD_CONTACT, LinearStructure, LinkTable,
                                Loads, NewtonOptions, Recording, generalized_alpha_run)
from .state import State
from .system import SimulationError, System
from .tangent import Tangent, linearisation_tape, no_tangent, tangent_replay, zero_loads


_REASONS = {
    NONFINITE: "the response became non-finite (NaN or overflow)",
    SFD_CONTACT: "an SFD ring reached the damper clearance (eccentricity ratio {eps:.4f} >= limit)",
    BOUND_EXCEEDED: "a link displacement exceeded its physical bound (bound_factor x clearance or gap)",
    NEWTON_FAILED: "the Newton iteration on the link forces did not converge",
}


class Advanced(NamedTuple):
    """What :func:`advance` returns: the recorded displacements and velocities (steps x DOFs),
    the Newton updates per step, the largest SFD eccentricity ratio of the call, per recorded
    step the largest of that step, the work done (:data:`WORK_COUNTS` -> count) and, if asked
    for, the run's :class:`LinkTrajectory` (else None)."""

    rec_q: np.ndarray
    rec_v: np.ndarray
    newton_per_step: float
    eps_peak: float
    rec_eps: np.ndarray
    work: dict
    links: "LinkTrajectory | None" = None


@dataclass
class LinkTrajectory:
    """A run's start ``(t, q, v, angles)`` and every step's converged link coordinates and their
    predictors (``rows``: steps, 3 x 2L; block order of the links): what :func:`replay_tangent`
    needs to carry tangent vectors along the run without running it again; ``tape``, the steps'
    linearisations, made by the first replay (:class:`~.tangent.Linearisation`; None before)."""

    t: float
    q: np.ndarray
    v: np.ndarray
    angles: np.ndarray
    rows: np.ndarray
    tape: object = None


#: the work counters of a run (steps, Newton updates, link-force evaluations, factorizations)
WORK_COUNTS = ("steps", "newton_updates", "link_evaluations", "factorizations")


def run_inputs(system: System, angles):
    """The kernel's structure, loads and link table for a run whose spools start at ``angles``
    (rad), and its structure and loads without loads (what tangent vectors see)."""
    sa = system.step_arrays
    L = system.links
    angle0 = np.asarray(angles, float)
    exc_phase = system.exc_phase + angle0[system.exc_spool]
    linear = LinearStructure(sa["h_ptr"], sa["h_idx"], sa["h_val"], sa["a_val"], sa["blk_start"], sa["blk_inv"],
                             sa["blk_hist"], sa["q_force"])
    loads = Loads(sa["f_const"], sa["exc_dofs"], system.exc_amp, system.exc_omega, exc_phase, sa["exc_cols"])
    links = LinkTable(sa["dof_a"], sa["dof_b"], sa["PT"], sa["p_ranges"], sa["S"], L.kinds, L.params, system.omegas,
                      angle0, L.dirs, L.bound, float(system.case.integration.stepper.sfd_eps_limit))
    return linear, loads, links


def _tangent_in(system: System, tangent, m2: int) -> Tangent:
    """``(dq, dv, da)`` (k, n; assembly order) as the kernel's :class:`~.tangent.Tangent` (block order)."""
    perm = system.step_arrays["perm"]
    dq, dv, da = (np.ascontiguousarray(np.atleast_2d(d)[:, perm]) for d in tangent)
    return Tangent(dq, dv, da, np.zeros((dq.shape[0], m2)), np.zeros_like(dq))


def _tangent_out(system: System, tan: Tangent, tangent) -> None:
    """The kernel's vectors back into the caller's ``(dq, dv, da)``, in place."""
    perm = system.step_arrays["perm"]
    for mine, theirs in zip((tan.dq, tan.dv, tan.da), tangent):
        np.atleast_2d(theirs)[:, perm] = mine


def advance(system: System, state: State, n_steps: int, rec_dofs=None, newton_tol: float | None = None,
            tangent=None, keep_links: bool = False) -> Advanced:
    """Integrate ``n_steps`` from ``state`` (in place), recording ``rec_dofs`` every step.

    ``newton_tol`` (m) tightens the link solve's tolerance below the case's for this call: for
    differences of nearby trajectories (shooting, Lyapunov exponents), which the solver's own
    convergence error would otherwise swamp. ``tangent``: ``(dq, dv, da)``, arrays (k, n) of k
    tangent vectors at ``state`` (assembly order), advanced in place by the exact tangent of
    the steps (:mod:`.tangent`). ``keep_links``: also return the run's
    :class:`LinkTrajectory` (3 x 2L numbers a step), from which :func:`replay_tangent` carries
    tangent vectors along this run later. Returns an :class:`Advanced`.

    The kernel runs in local time from 0 with the spools starting at
    ``state.angles``; the state's time and angles move on by ``n_steps dt``.

    Raises
    ------
    SimulationError
        On divergence, naming the case and the speed.
    """
    sa = system.step_arrays
    integ = system.case.integration.stepper
    rec_idx = np.zeros(0, dtype=np.int64) if rec_dofs is None else sa["where"][system.assembly.dofs.indices(rec_dofs)]
    n_rec = n_steps if rec_dofs is not None else 0
    rec_q = np.zeros((n_rec, len(rec_idx)))
    rec_v = np.zeros((n_rec, len(rec_idx)))
    rec_eps = np.zeros(n_rec)
    perm = sa["perm"]
    m2 = sa["dof_a"].shape[0]
    start = LinkTrajectory(state.t, state.q.copy(), state.v.copy(), np.asarray(state.angles, float).copy(),
                           np.empty((int(n_steps) if keep_links else 0, 3 * m2)))
    q, v, a = state.q[perm], state.v[perm], state.a[perm]  # block order (set_time_step)
    linear, loads, links = run_inputs(system, state.angles)
    record = Recording(rec_idx, 1 if rec_dofs is not None else 0, rec_q, rec_v, rec_eps, start.rows)
    tol = integ.newton_tol if newton_tol is None else min(integ.newton_tol, float(newton_tol))
    if tangent is None:  # no vectors: the run never reads the loads they would see
        tan, linear0, loads0 = no_tangent(q.shape[0], m2), linear, loads
    else:
        tan = _tangent_in(system, tangent, m2)
        linear0, loads0 = zero_loads(linear, loads)
    status, done, newton, eps_peak, evaluations, factorizations = generalized_alpha_run(
        q, v, a, 0.0, sa["scheme"], int(n_steps), linear, loads, links, record,
        NewtonOptions(float(tol), int(integ.newton_max)), tan, linear0, loads0)
    state.q[perm], state.v[perm], state.a[perm] = q, v, a
    if tangent is not None:
        _tangent_out(system, tan, tangent)
    work = dict(zip(WORK_COUNTS, (int(done), int(newton), int(evaluations), int(factorizations))))
    if status != OK:
        t_fail = state.t + done * system.dt  # the end of the step where it happened
        reason = _REASONS[status].format(eps=eps_peak)
        if status == NEWTON_FAILED:
            reason += (f" within integration.newton_max = {int(integ.newton_max)} updates to integration.newton_tol = "
                       f"{float(tol):g} m (allowed: newton_max 1-1000; the default 30 converges "
                       "where the physics does)")
        raise SimulationError(f"{system.describe()}: diverged at t = {t_fail:.6g} s: {reason}")
    state.t += n_steps * system.dt
    state.angles = state.angles + system.omegas * (n_steps * system.dt)
    return Advanced(rec_q, rec_v, newton / max(n_steps, 1), eps_peak, rec_eps, work, start if keep_links else None)


def replay_tangent(system: System, trajectory: LinkTrajectory, tangent, tape=None) -> None:
    """Carry the tangent vectors ``tangent = (dq, dv, da)`` (k, n; assembly order; at the
    trajectory's start, in place) along the run that kept ``trajectory`` (:func:`advance` with
    ``keep_links``): the same numbers as carrying them along that run, at the cost of the
    tangent alone (no link solve; the first replay also linearises each step and keeps it,
    8 (2L)^2 + 64 L bytes a step, which the later ones read back). ``tape``: a
    :class:`~.tangent.Linearisation` of the same size to reuse for that (a run's tape is
    hundreds of MB at fine steps: allocating one per run costs its page faults), else one is
    allocated."""
    sa = system.step_arrays
    perm = sa["perm"]
    m2 = sa["dof_a"].shape[0]
    linear, loads, links = run_inputs(system, trajectory.angles)
    linear0, loads0 = zero_loads(linear, loads)
    tan = _tangent_in(system, tangent, m2)
    sc = sa["scheme"]
    steps = trajectory.rows.shape[0]
    if trajectory.tape is None:
        if tape is not None and tape.response.shape == (steps, m2, m2) and tape.kmat.shape[1] == system.links.n:
            tape.filled[0] = False
            trajectory.tape = tape
        else:
            trajectory.tape = linearisation_tape(steps, m2, system.links.n)
    tangent_replay(trajectory.q[perm], trajectory.v[perm], sc, steps, linear0, loads0, links, trajectory.rows,
                   trajectory.tape, tan)
    _tangent_out(system, tan, tangent)
