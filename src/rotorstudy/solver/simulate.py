"""Run one operating point: static start, transient, recorded steady state."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .generalized_alpha import BOUND_EXCEEDED, NEWTON_FAILED, NONFINITE, OK, SFD_CONTACT, generalized_alpha_run
from .system import SimulationError, System, static_equilibrium


@dataclass
class State:
    """Full state of the model at time ``t``: displacements (m), velocities (m/s), accelerations."""

    t: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def copy(self) -> "State":
        return State(self.t, self.q.copy(), self.v.copy(), self.a.copy())


@dataclass
class Record:
    """Recorded steady-state samples, one row per time step."""

    t: np.ndarray
    dofs: list  # (node, direction) keys
    q: np.ndarray  # (n_t, n_dofs), m
    v: np.ndarray  # (n_t, n_dofs), m/s
    newton_per_step: float
    eps_peak: float


def start_state(system: System) -> State:
    """Static equilibrium under gravity with zero velocity, at t = 0."""
    q = static_equilibrium(system)
    v = np.zeros_like(q)
    return State(0.0, q, v, system.acceleration(q, v, 0.0))


def restart_state(system: System, state: State) -> State:
    """Continue from another speed's final state: keep q and v, make a consistent with this system."""
    return State(state.t, state.q.copy(), state.v.copy(), system.acceleration(state.q, state.v, state.t))


_REASONS = {
    NONFINITE: "the response became non-finite (NaN or overflow)",
    SFD_CONTACT: "an SFD ring reached the damper clearance (eccentricity ratio {eps:.4f} >= limit)",
    BOUND_EXCEEDED: "a link displacement exceeded its physical bound (bound_factor x clearance or gap)",
    NEWTON_FAILED: "the Newton iteration on the link forces did not converge",
}


def advance(system: System, state: State, n_steps: int, rec_dofs=None) -> tuple:
    """Integrate ``n_steps`` from ``state`` (in place), recording ``rec_dofs`` every step.

    Raises
    ------
    SimulationError
        On divergence, naming the case and the speed.
    """
    sa = system.step_arrays
    integ = system.case.integration
    rec_idx = np.zeros(0, dtype=np.int64) if rec_dofs is None else sa["where"][system.assembly.dofs.indices(rec_dofs)]
    n_rec = n_steps if rec_dofs is not None else 0
    rec_q = np.zeros((n_rec, len(rec_idx)))
    rec_v = np.zeros((n_rec, len(rec_idx)))
    perm = sa["perm"]
    q, v, a = state.q[perm], state.v[perm], state.a[perm]  # block order (set_time_step)
    L = system.links
    status, done, newton, eps_peak, evaluations, factorizations = generalized_alpha_run(
        q, v, a, state.t, system.dt, int(n_steps), sa["rho_inf"],
        sa["h_ptr"], sa["h_idx"], sa["h_val"], sa["a_val"], sa["blk_start"], sa["blk_inv"],
        sa["f_const"], sa["exc_dofs"], system.exc_amp, system.exc_omega, system.exc_phase,
        sa["dof_a"], sa["dof_b"], sa["PT"], sa["p_ranges"], sa["S"], L.kinds, L.params, system.omegas, L.dirs,
        rec_idx, 1 if rec_dofs is not None else 0, rec_q, rec_v,
        float(integ["newton_tol"]), int(integ["newton_max"]), L.bound,
    )
    state.q[perm], state.v[perm], state.a[perm] = q, v, a
    system.run_stats = dict(steps=int(done), newton_updates=int(newton), link_evaluations=int(evaluations),
                            factorizations=int(factorizations))
    if status == OK and eps_peak >= float(integ["sfd_eps_limit"]):
        status = SFD_CONTACT
    if status != OK:
        t_fail = state.t + done * system.dt
        reason = _REASONS[status].format(eps=eps_peak)
        raise SimulationError(f"{system.describe()}: diverged at t = {t_fail:.6g} s: {reason}")
    state.t += n_steps * system.dt
    return rec_q, rec_v, newton / max(n_steps, 1), eps_peak


def run_operating_point(system: System, state: State | None = None, transient_revolutions=None,
                        record_revolutions=None, record_nodes=None) -> tuple:
    """Transient then recorded steady state at the system's speed.

    Parameters
    ----------
    state : State, optional
        Start state (default: static equilibrium under gravity).
    transient_revolutions, record_revolutions : float, optional
        Revolutions of the reference spool (defaults: the case's integration settings).
    record_nodes : list of int, optional
        Nodes whose ``x`` and ``y`` are recorded (default: the case's record_nodes).

    Returns
    -------
    (Record, State)
        The recorded samples and the final state (for continuation).
    """
    integ = system.case.integration
    n_rev = system.steps_per_revolution
    tr = integ["transient_revolutions"] if transient_revolutions is None else transient_revolutions
    rr = integ["record_revolutions"] if record_revolutions is None else record_revolutions
    nodes = system.case.record_nodes if record_nodes is None else record_nodes
    state = start_state(system) if state is None else state
    advance(system, state, int(round(tr * n_rev)))
    dofs = [(nd, d) for nd in nodes for d in ("x", "y")]
    t_start = state.t
    n_rec = int(round(rr * n_rev))
    rec_q, rec_v, newton, eps_peak = advance(system, state, n_rec, dofs)
    t = t_start + system.dt * np.arange(1, n_rec + 1)
    return Record(t=t, dofs=dofs, q=rec_q, v=rec_v, newton_per_step=newton, eps_peak=eps_peak), state


def largest_lyapunov(system: System, state: State, revolutions: int, d0: float = 1e-9) -> float:
    """Largest Lyapunov exponent (1/s) of the model at this speed, from two nearby trajectories.

    The second trajectory starts ``d0`` (m, in the displacement-velocity norm
    with velocities scaled by the reference spool's period) away in a random
    direction and is renormalised to ``d0`` after every revolution of the
    reference spool. ``state`` should be on the attractor (after a transient);
    it is advanced in place. The Newton tolerance is tightened to ``d0 / 1e4``
    for the run: otherwise the solver's own convergence error, different on
    the two trajectories, would grow the separation by itself.
    """
    integ = system.case.integration
    saved_tol = integ["newton_tol"]
    integ["newton_tol"] = min(saved_tol, d0 * 1e-4)
    try:
        return _largest_lyapunov(system, state, revolutions, d0)
    finally:
        integ["newton_tol"] = saved_tol


def _largest_lyapunov(system: System, state: State, revolutions: int, d0: float) -> float:
    rng = np.random.default_rng(7)
    period = system.steps_per_revolution * system.dt
    w_v = period / (2 * np.pi)  # velocity weight: m/s -> m

    def dist(a: State, b: State) -> float:
        return float(np.sqrt(np.sum((a.q - b.q) ** 2) + np.sum((w_v * (a.v - b.v)) ** 2)))

    dq = rng.normal(size=state.q.shape)
    dv = rng.normal(size=state.v.shape) / w_v
    scale = d0 / np.sqrt(np.sum(dq**2) + np.sum((w_v * dv) ** 2))
    other = State(state.t, state.q + scale * dq, state.v + scale * dv, state.a.copy())
    # the integrator's accelerations are its own (generalized-alpha satisfies the equation of
    # motion at intermediate instants), so only the difference comes from the equation of motion
    other.a = state.a + system.acceleration(other.q, other.v, other.t) - system.acceleration(state.q, state.v, state.t)
    total = 0.0
    for _ in range(revolutions):
        advance(system, state, system.steps_per_revolution)
        advance(system, other, system.steps_per_revolution)
        d = dist(state, other)
        total += np.log(d / d0)
        f = d0 / d
        other.q = state.q + f * (other.q - state.q)
        other.v = state.v + f * (other.v - state.v)
        other.a = state.a + f * (other.a - state.a)
    return total / (revolutions * period)
