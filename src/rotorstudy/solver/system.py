"""From a case and a speed to the arrays the integrator runs on.

:func:`build_system` assembles the engine with the case's supports, collects
the active nonlinear links into a link table, and precomputes the matrices of
the Newmark step for the speed's time step. :func:`static_equilibrium` finds
the nonlinear equilibrium under gravity that runs start from.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from fractions import Fraction

import numpy as np

from ..engine.assembly import Assembly, assemble
from ..engine.kinematics import RPM, common_period, spool_speeds
from ..engine.model import Engine, load_engine
from ..engine.reduction import component_modes
from ..forces import bearing, rub
from ..forces import kinds as kinds_registry
from ..forces.links import (BEARING, N_PARAMS, PHASE_SOURCE, RUB, direction_table, link_forces, link_jacobians,
                            link_phases, share_phases)
from ..yamlio import raise_problems
from .case import MAX_STEPS_PER_REVOLUTION, Case, CaseError, reference_problems
from .schemes import time_scheme
from .linear_step import (_block_solve, block_inverse, block_order, column_ranges,
                          effective_matrix, fused_history_operator, harmonic_columns, history_operator,
                          use_fused_history)


class SimulationError(RuntimeError):
    """A run that cannot go on (divergence, SFD contact, Newton failure)."""


@dataclass
class LinkTable:
    names: list
    kinds: np.ndarray
    params: np.ndarray
    dof_a: np.ndarray  # (2L,)
    dof_b: np.ndarray  # (2L,)
    bound: np.ndarray  # (2L,)
    dirs: np.ndarray  # (L, 5, n_max) element direction tables (forces.links.direction_table)

    @property
    def n(self) -> int:
        return len(self.names)


@dataclass
class System:
    """Everything one operating point's integration needs (SI units)."""

    case: Case
    engine: Engine
    assembly: Assembly
    rpm: float
    speeds: dict  # spool -> rad/s
    omegas: np.ndarray  # spool order of engine.spools
    Ct: np.ndarray
    links: LinkTable
    B: np.ndarray
    exc_dofs: np.ndarray  # (n_exc, 2) x and y DOF of each unbalance
    exc_amp: np.ndarray  # (n_exc,) U * omega^2, N
    exc_omega: np.ndarray
    exc_phase: np.ndarray  # (n_exc,) angle of the unbalance on its spool, rad
    exc_spool: np.ndarray  # (n_exc,) index of its spool in ``omegas``
    dt: float = 0.0
    steps_per_revolution: int = 0
    step_arrays: dict = field(default_factory=dict, repr=False)

    @property
    def n(self) -> int:
        return self.assembly.dofs.n

    def angles_at(self, t: float) -> np.ndarray:
        """Spool angles (rad) at time ``t`` of a run that starts with every angle at 0."""
        return self.omegas * t

    def external_force(self, angles: np.ndarray) -> np.ndarray:
        """Gravity and unbalance loads (N) with the spools at ``angles`` (rad)."""
        f = self.assembly.f_gravity.copy()
        for (ix, iy), amp, ph, sp in zip(self.exc_dofs, self.exc_amp, self.exc_phase, self.exc_spool):
            f[ix] += amp * np.cos(angles[sp] + ph)
            f[iy] += amp * np.sin(angles[sp] + ph)
        return f

    def link_state(self, q: np.ndarray, v: np.ndarray, angles: np.ndarray, complete: bool = False):
        """Link forces ``g`` and derivatives ``(kmat, dmat)`` at a full state with the spools at
        ``angles`` (NumPy side), and the largest SFD eccentricity ratio. ``complete``: every
        link's whole Jacobian, the SFD films' position stiffness included
        (:func:`~rotorstudy.forces.links.link_jacobians`), as the exact tangent needs it."""
        r = self.B.T @ q
        rd = self.B.T @ v
        nl = self.links.n
        g = np.zeros(2 * nl)
        kmat = np.zeros((nl, 2, 2))
        dmat = np.zeros((nl, 2, 2))
        L = self.links
        phase = np.zeros((nl, 2))
        link_phases(0.0, L.kinds, L.params, self.omegas, np.asarray(angles, float), phase)
        forces = link_jacobians if complete else link_forces
        eps = forces(r, rd, phase, L.kinds, L.params, self.omegas, L.dirs, g, kmat, dmat)
        return g, kmat, dmat, eps

    def acceleration(self, q: np.ndarray, v: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """``M^-1 (f - Ct v - K q + B g)`` with the spools at ``angles`` (rad)."""
        g, *_ = self.link_state(q, v, angles)
        a = self.assembly
        return a.solve_mass(self.external_force(angles) + self.B @ g - self.Ct @ v - a.K @ q)

    def acceleration_tangent(self, q: np.ndarray, v: np.ndarray, angles: np.ndarray, dq, dv) -> np.ndarray:
        """The derivative of :meth:`acceleration` along ``(dq, dv)`` (rows of tangent vectors, or
        one): ``M^-1 (-K dq - Ct dv - B (K_l B^T dq + D_l B^T dv))`` with every link's complete
        Jacobians at the state (:meth:`link_state` ``complete``)."""
        _, kmat, dmat, _ = self.link_state(q, v, angles, complete=True)
        nl = self.links.n
        dq, dv = np.atleast_2d(dq).T, np.atleast_2d(dv).T
        dr, drd = self.B.T @ dq, self.B.T @ dv
        k = dq.shape[1]
        dg = -(np.einsum("lij,ljk->lik", kmat, dr.reshape(nl, 2, k))
               + np.einsum("lij,ljk->lik", dmat, drd.reshape(nl, 2, k))).reshape(2 * nl, k)
        a = self.assembly
        return a.solve_mass(self.B @ dg - self.Ct @ dv - a.K @ dq).T

    @property
    def reference_omega(self) -> float:
        """Speed of the reference spool, rad/s."""
        return self.rpm * RPM

    def forcing_orders(self) -> dict:
        """Every periodic excitation of this operating point as an order of the reference spool.

        Unbalances turn with their spool; a rolling bearing's force repeats at
        its ball-pass frequency ``n_rolling * cage_ratio`` times its spool's
        (the varying-compliance frequency, eq 30); a rub's at its blade-passing
        frequency ``n_blades`` times its spool's. Gravity is constant and the
        gyroscopic terms do not force. Keys name the source.
        """
        w_ref = self.reference_omega
        out = {}
        for u, om in zip(self.case.unbalance, self.exc_omega):
            out[f"unbalance at node {u['node']}"] = om / w_ref
        L = self.links
        for l, name in enumerate(L.names):
            forcing = kinds_registry.by_code(L.kinds[l]).forcing(L.params[l], self.omegas, w_ref)
            if forcing is not None:
                out[f"{forcing[0]} of {name}"] = forcing[1]
        return out

    def vc_orders(self) -> dict:
        """The varying-compliance orders ``B_n`` (eq 30: ball passes per revolution of its own
        spool) of the active rolling bearings, by spool name (sorted, distinct)."""
        spools = list(self.engine.spools)
        out = {s: set() for s in spools}
        L = self.links
        for l in np.nonzero(L.kinds == BEARING)[0]:
            p = L.params[l]
            out[spools[int(p[bearing.SPOOL])]].add(float(round(p[bearing.N_ROLLING] * p[bearing.CAGE_RATIO], 6)))
        return {s: sorted(v) for s, v in out.items()}

    def forcing_period(self) -> Fraction | None:
        """The period of the whole forcing, in revolutions of the reference spool
        (:func:`~rotorstudy.engine.kinematics.common_period` of :meth:`forcing_orders`);
        ``None`` if the forcing is quasi-periodic (an order is not a ratio of small integers)
        or if nothing forces the engine."""
        return common_period(self.forcing_orders().values())

    def spool_period(self) -> Fraction | None:
        """The common period of the spools' rotations, reference revolutions (3 at speed ratio 1.5)."""
        return common_period(self.omegas / self.reference_omega)

    def sections(self) -> dict:
        """The Poincare sections of this operating point: label -> ``(spool index, order)``.

        A section is taken whenever ``order`` times the angle of that spool is a
        whole number of turns: ``"<spool>"`` once per revolution of each spool,
        ``"common"`` once per common period of the spools and ``"forcing"``
        once per forcing period (:meth:`forcing_period`), when they exist.
        """
        out = {name: (i, 1.0) for i, name in enumerate(self.engine.spools)}
        ref = int(np.argmin(np.abs(self.omegas - self.reference_omega)))
        common = self.spool_period()
        if common is not None:
            out["common"] = (ref, float(1 / common))
        forcing = self.forcing_period()
        if forcing is not None:
            out["forcing"] = (ref, float(1 / forcing))
        return out

    def describe(self) -> str:
        ratio = "" if self.case.speed_ratio is None else f", speed ratio {self.case.speed_ratio:g}"
        return f"case {self.case.name!r} at {self.rpm:.1f} rpm{ratio}"

    def time_step_note(self) -> str:
        """The step used, and whether ``max_time_step`` raised the case's steps per revolution
        (then a change of ``steps_per_revolution`` below the raised number changes nothing)."""
        integ = self.case.integration
        asked = int(integ.steps_per_revolution)
        capped = steps_per_revolution(self.case, self.rpm)  # before the alignment to the forcing period
        note = f"time step {self.dt:.4g} s ({self.steps_per_revolution} steps per revolution of the reference spool"
        if capped > asked:
            note += (f"; integration.steps_per_revolution {asked} raised by integration.max_time_step "
                     f"{float(integ.max_time_step):g} s")
        forcing = self.forcing_period()
        if self.steps_per_revolution > capped and forcing is not None:
            note += (f"; raised from {capped} to a multiple of {forcing.denominator}: the forcing period of {forcing} "
                     "revolutions a whole number of steps")
        return note + ")"


def _link_table(engine: Engine, assembly: Assembly, case: Case) -> LinkTable:
    dofs = assembly.dofs
    spool_index = {s: i for i, s in enumerate(engine.spools)}
    names, kinds, params, da, db, bound = [], [], [], [], [], []
    bf = float(case.integration.bound_factor)

    def add(name, kind, row, node_a, node_b, lim):
        names.append(name)
        kinds.append(kind)
        params.append(row)
        for d in ("x", "y"):
            da.append(dofs.index(node_a, d))
            db.append(dofs.index(node_b, d) if node_b is not None else -1)
            bound.append(lim)

    for kind in kinds_registry.KINDS:  # in code order; each kind says which of its links the case turns on
        for link in engine.links.get(kind.SECTION, []):
            if kind.active(case, link):
                add(link.name, kind.KIND, kind.row(link, spool_index), *kind.nodes(link), kind.bound(link, bf))
    kinds = np.array(kinds, dtype=np.int64)
    params = np.array(params, dtype=float).reshape(-1, N_PARAMS)
    share_phases(kinds, params)
    return LinkTable(
        names=names,
        kinds=kinds,
        params=params,
        dof_a=np.array(da, dtype=np.int64),
        dof_b=np.array(db, dtype=np.int64),
        bound=np.array(bound, dtype=float),
        dirs=direction_table(kinds, params),
    )


def build_system(case: Case, rpm: float, engine: Engine | None = None, like: System | None = None) -> System:
    """Assemble the case's engine and set up the integration at ``rpm`` (reference spool).

    Parameters
    ----------
    case : Case
    rpm : float
        Reference spool speed, rpm (> 0).
    engine : Engine, optional
        Already loaded engine with the case's overrides (saves re-reading).
    like : System, optional
        The same case at another speed: its speed-independent parts (assembly,
        link table, ``B``, rub reference positions) are shared instead of
        built again. A system of another case with the same links lends only
        its rub reference positions (static, so independent of speed).
    """
    if not 0 < rpm <= MAX_RPM:
        raise CaseError(f"{case.source_path}: speed: {rpm!r} rpm; allowed: 0 < speed <= {MAX_RPM:g} rpm")
    if engine is None:
        engine = load_engine(case.engine_path, overrides=case.engine_overrides())
    if like is None or like.case is not case:
        raise_problems(case.source_path, reference_problems(case, engine), CaseError)
    if like is not None and like.case is case and like.engine is engine:
        # the same case at another speed: the matrices, the links and their rub
        # reference positions do not depend on speed
        assembly, links, B = like.assembly, like.links, like.B
    else:
        assembly, links, B = _speed_independent_parts(case, engine)
    speeds = spool_speeds(engine, rpm, case.speed_ratio)
    omegas = np.array([speeds[s] for s in engine.spools])
    Ct = assembly.C + assembly.gyroscopic(speeds)
    exc_dofs, exc_amp, exc_omega, exc_phase, exc_spool = [], [], [], [], []
    spool_index = {name: i for i, name in enumerate(engine.spools)}
    for i, u in enumerate(case.unbalance):
        node = u["node"]
        spool = engine.spool_of_node(node)
        om = speeds[spool]
        exc_dofs.append(assembly.translation_pair(node))
        exc_amp.append(u["value"] * om * om)
        exc_omega.append(om)
        exc_phase.append(np.deg2rad(u.get("phase_deg", 0.0)))
        exc_spool.append(spool_index[spool])
    system = System(
        case=case, engine=engine, assembly=assembly, rpm=float(rpm), speeds=speeds, omegas=omegas,
        Ct=Ct, links=links, B=B,
        exc_dofs=np.array(exc_dofs, dtype=np.int64).reshape(-1, 2),
        exc_amp=np.array(exc_amp, dtype=float), exc_omega=np.array(exc_omega, dtype=float),
        exc_phase=np.array(exc_phase, dtype=float), exc_spool=np.array(exc_spool, dtype=np.int64),
    )
    _set_linear_bearings(system)
    if like is None or like.links.names != links.names:
        centre_rubs_on_static_position(system)
    elif like.links is not links:
        rubs = links.kinds == RUB
        links.params[rubs, rub.X0:rub.Y0 + 1] = like.links.params[rubs, rub.X0:rub.Y0 + 1]
    set_time_step(system, steps_per_revolution(case, rpm, system.forcing_period()))
    return system


def _speed_independent_parts(case: Case, engine: Engine):
    """The case's assembled (or reduced) matrices, its link table and the link map ``B``
    (DOFs x 2 links)."""
    try:
        assembly = assemble(engine, bearings_linear=case.variant == "linear", spring_overrides=case.springs)
    except KeyError as exc:
        raise CaseError(f"{case.source_path}: supports.springs: {exc.args[0]}") from exc
    links = _link_table(engine, assembly, case)
    if case.reduction is not None:
        assembly, links = _reduced(case, assembly, links)
    B = np.zeros((assembly.dofs.n, 2 * links.n))
    for j, (ia, ib) in enumerate(zip(links.dof_a, links.dof_b)):
        B[ia, j] += 1.0
        if ib >= 0:
            B[ib, j] -= 1.0
    return assembly, links, B


def _reduced(case: Case, assembly: Assembly, links: LinkTable):
    """The case's component-mode model: the links', unbalances', recorded and ``keep_nodes``'
    translations as interface (:func:`~rotorstudy.engine.reduction.component_modes`), with the
    link table moved onto its coordinates."""
    keys = assembly.dofs.keys
    interface = [keys[i] for i in np.concatenate([links.dof_a, links.dof_b]) if i >= 0]
    nodes = [u["node"] for u in case.unbalance] + list(case.record_nodes) + list(case.reduction.get("keep_nodes", []))
    interface += [(node, d) for node in nodes for d in ("x", "y")]
    try:
        reduced = component_modes(assembly, interface, float(case.reduction["max_frequency"]))
    except ValueError as exc:
        raise CaseError(f"{case.source_path}: reduction: {exc}") from exc

    def moved(dofs):
        return np.array([reduced.dofs.index(*keys[i]) if i >= 0 else -1 for i in dofs], dtype=np.int64)

    links.dof_a, links.dof_b = moved(links.dof_a), moved(links.dof_b)
    return reduced, links


def _set_linear_bearings(system: System) -> None:
    """The rows of the links whose coefficients follow the speed (linear bearings: their table
    at their own spool's rpm), on a copy of the shared link table's parameters; a speed outside
    a table is refused."""
    L = system.links
    by_name = {link.name: link for links in system.engine.links.values() for link in links}
    params = None
    for l, name in enumerate(L.names):
        kind = kinds_registry.by_code(L.kinds[l])
        try:
            row = kind.row_at_speed(by_name[name], system.speeds)
        except ValueError as exc:
            raise CaseError(f"{system.engine.path}: {exc}") from exc
        if row is None:
            continue
        if params is None:
            params = L.params.copy()
        params[l] = row
        params[l, PHASE_SOURCE] = l
    if params is None:
        return
    system.links = replace(L, params=params)


#: the highest reference speed a system is built for, rpm (a typo guard: 2.5 times the fastest
#: small gas turbines)
MAX_RPM = 500000.0


#: the most that aligning the step with a forcing period of a fraction of a revolution may add to
#: the steps per revolution (a share of them; beyond it the step is left as it is)
MAX_ALIGNMENT_SHARE = 0.125


def steps_per_revolution(case: Case, rpm: float, forcing_period: Fraction | None = None) -> int:
    """The case's steps per reference revolution, raised so that ``dt <= max_time_step``, then to
    a whole number of steps per forcing period.

    At low speed a fixed number of steps per revolution gives time steps so
    long that the bearing contacts (ball-pass and VC frequencies, contact
    resonances near 20 kHz) are poorly resolved and Newton struggles; the cap
    keeps ``dt`` at most ``max_time_step`` (default 25 us).

    A forcing period of ``p/q`` revolutions (in lowest terms; a rig forced by its bearings'
    varying compliance alone has one of a fraction of a revolution, 2/9 for 12 balls at a cage
    ratio of 0.375) is a whole number of steps only if ``q`` divides the steps per revolution:
    otherwise a periodic response sampled a lag of many periods apart is compared with itself at
    a drifting phase and never repeats to the tolerance (the steady-state test's lag is a whole
    number of forcing periods). The steps are raised to the next multiple of ``q`` where that adds
    at most :data:`MAX_ALIGNMENT_SHARE` of them.
    """
    n = int(case.integration.steps_per_revolution)
    period = 60.0 / rpm
    raised = period / float(case.integration.max_time_step)
    if raised > MAX_STEPS_PER_REVOLUTION:
        raise CaseError(
            f"{case.source_path}: integration.max_time_step: {case.integration.max_time_step!r} s asks for "
            f"{raised:.3g} steps per revolution at {rpm:g} rpm; allowed: at most {MAX_STEPS_PER_REVOLUTION} "
            f"(max_time_step >= {period / MAX_STEPS_PER_REVOLUTION:.3g} s at this speed)")
    n = max(n, int(np.ceil(raised)))
    q = forcing_period.denominator if forcing_period is not None else 1
    aligned = q * -(-n // q)
    return aligned if aligned - n <= MAX_ALIGNMENT_SHARE * n else n


def set_time_step(system: System, steps_per_revolution: int, fused: bool | None = None) -> None:
    """Precompute the step matrices for ``dt = T_ref / steps_per_revolution``.

    Everything the kernel sees is in block order (:func:`block_order`): ``perm``
    maps solver positions to DOFs, and :func:`advance` permutes the state in and out.
    ``fused`` chooses the form of the step's linear part (default: the cheaper one,
    :func:`~rotorstudy.solver.linear_step.use_fused_history`); both give the same step.
    """
    period = 60.0 / system.rpm
    dt = period / steps_per_revolution
    a = system.assembly
    sc = time_scheme(system.case.integration).constants(dt)
    A = effective_matrix(a.K, system.Ct, a.M, sc)
    perm, blk_start = block_order(A)
    where = np.empty_like(perm)
    where[perm] = np.arange(len(perm))

    def reorder(m):
        return m[np.ix_(perm, perm)]

    M, Ct, K, A = reorder(a.M), reorder(system.Ct), reorder(a.K), reorder(A)
    blk_inv = block_inverse(A, blk_start)
    B = system.B[perm]
    P = np.zeros_like(B)
    for b in range(len(blk_start) - 1):
        s0, s1 = blk_start[b], blk_start[b + 1]
        P[s0:s1] = blk_inv[b, : s1 - s0, : s1 - s0] @ B[s0:s1]
    h_ptr, h_idx, h_val, a_val = history_operator(K, Ct, M, A, sc)
    L = system.links

    def moved(dofs):
        return np.where(dofs >= 0, where[np.maximum(dofs, 0)], -1).astype(np.int64)

    exc_dofs = moved(system.exc_dofs)
    f_const = a.f_gravity[perm]
    if use_fused_history(blk_start, len(h_idx)) if fused is None else fused:
        blk_hist = fused_history_operator(M, Ct, A, blk_start, sc)
        q_force = np.zeros_like(f_const)
        _block_solve(blk_start, blk_inv, f_const / (1.0 - sc.af), q_force)
        exc_cols = harmonic_columns(blk_inv, blk_start, exc_dofs)
    else:  # the sparse form: empty arrays of the kernel's types
        blk_hist, q_force, exc_cols = np.zeros((0, 2, 1, 1)), np.zeros(0), np.zeros((0, 2, 1))
    arrays = dict(perm=perm, blk_start=blk_start, blk_inv=blk_inv, PT=np.ascontiguousarray(P.T),
                  p_ranges=column_ranges(P, blk_start), S=np.ascontiguousarray(B.T @ P), scheme=sc,
                  h_ptr=h_ptr, h_idx=h_idx, h_val=h_val, a_val=a_val, f_const=f_const,
                  blk_hist=blk_hist, q_force=q_force, exc_cols=exc_cols,
                  dof_a=moved(L.dof_a), dof_b=moved(L.dof_b), exc_dofs=exc_dofs, where=where)
    system.dt = dt
    system.steps_per_revolution = steps_per_revolution
    system.step_arrays = arrays


def centre_rubs_on_static_position(system: System) -> None:
    """Measure every rub gap from the static disk-casing position under gravity.

    Blade tip clearances are set on the assembled engine, so the gap ``delta``
    of eq (14) is taken from the gravity-loaded equilibrium (found without the
    rub), not from the undeformed geometry (assumed; the paper does not say).
    """
    rubs = np.nonzero(system.links.kinds == RUB)[0]
    if len(rubs) == 0:
        return
    params = system.links.params
    params[rubs, rub.X0:rub.Y0 + 1] = 0.0
    q = static_equilibrium(system, without=tuple(int(l) for l in rubs))
    r = system.B.T @ q
    for l in rubs:
        params[l, rub.X0:rub.Y0 + 1] = r[2 * l:2 * l + 2]


def static_equilibrium(system: System, tol: float = 1e-13, max_iter: int = 300, without: tuple = ()) -> np.ndarray:
    """Nonlinear static equilibrium under gravity: ``K q = f_g + B g(B^T q, 0, 0)``.

    ``without``: indices of links left out of the balance altogether (their force and tangent,
    and the floor below), as the rubs are for their own reference position.

    A Newton iteration whose Jacobian adds a floor stiffness on the bearing
    coordinates, so that a rotor that starts inside its bearing clearance
    (zero contact stiffness) still moves towards contact; the floor halves at
    every iteration (the true tangent then gives Newton's quadratic
    convergence once the contacts have formed), with a backtracking
    line search on the residual: contact forces are only piecewise smooth, and
    a full step can jump across a blade's contact edge and back for ever.
    """
    a = system.assembly
    K, B, f = a.K, system.B, a.f_gravity
    n = system.n
    q = np.zeros(n)
    if system.links.n == 0:
        return np.linalg.solve(K, f)
    floor = np.array([kinds_registry.by_code(k).STATIC_FLOOR for k in system.links.kinds])
    zero_v = np.zeros(n)
    angles = np.zeros(len(system.omegas))
    active = np.ones(system.links.n, bool)
    active[list(without)] = False
    floor = np.where(active, floor, 0.0)
    keep = np.repeat(active, 2)

    def residual(q):
        g, kmat, _, _ = system.link_state(q, zero_v, angles)
        if not active.all():  # the left-out links' force and tangent are not part of the balance
            g = np.where(keep, g, 0.0)
            kmat = np.where(active[:, None, None], kmat, 0.0)
        return f + B @ g - K @ q, kmat

    # converged: the force balance holds to a part in 1e9 of the largest load, or a full
    # Newton step is below tol; a line search that finds no descent is not convergence (it
    # used to be taken for it, leaving a rotor hanging in its bearing clearance)
    force_tol = 1e-9 * max(float(np.abs(f).max()), 1.0)
    res, kmat = residual(q)
    for it in range(max_iter):
        if np.abs(res).max() <= force_tol:
            return q
        Kd = np.zeros((2 * system.links.n,) * 2)
        for l in range(system.links.n):
            Kd[2 * l:2 * l + 2, 2 * l:2 * l + 2] = kmat[l] + floor[l] * 0.5 ** min(it, 60) * np.eye(2)
        J = K + B @ Kd @ B.T
        dq = np.linalg.solve(J, res)
        if np.max(np.abs(dq)) < tol:
            return q + dq
        norm = np.linalg.norm(res)
        lam = 1.0
        for _ in range(40):
            trial, kt = residual(q + lam * dq)
            if np.linalg.norm(trial) < norm:
                break
            lam *= 0.5
        q, res, kmat = q + lam * dq, trial, kt  # the shortest step if none descends: it moves off the kink
    raise SimulationError(
        f"{system.describe()}: static equilibrium under gravity did not converge in {max_iter} iterations "
        f"(force residual {np.abs(res).max():.3g} N of loads up to {np.abs(f).max():.3g} N)"
    )
