"""Assembly of the global matrices of an engine, in one place.

``assemble`` turns an :class:`~rotorstudy.engine.model.Engine` into the
matrices of

    M q'' + (C + sum_s Omega_s G_s) q' + K q = f_gravity + f_unbalance(t) + B g(B^T q, B^T q', t)

with ``Omega_s`` the spin speed of spool ``s`` (rad/s) and ``g`` the forces of
the nonlinear links in their relative coordinates (``B`` maps them).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .elements import BEAM_DIRECTIONS, POINT_DIRECTIONS, Spring
from .model import Engine


@dataclass(frozen=True)
class DofMap:
    """Names every DOF: ``keys[i] == (node, direction)``."""

    keys: tuple

    @property
    def n(self) -> int:
        return len(self.keys)

    def index(self, node: int, direction: str) -> int:
        return self._lookup[(node, direction)]

    def indices(self, keys) -> np.ndarray:
        return np.array([self._lookup[k] for k in keys], dtype=np.int64)

    def __post_init__(self):
        object.__setattr__(self, "_lookup", {k: i for i, k in enumerate(self.keys)})

    def labels(self) -> list:
        return [f"{n}:{d}" for n, d in self.keys]


def build_dofmap(engine: Engine) -> DofMap:
    """Beam nodes first (4 DOFs each, by node id), then point masses (2 DOFs)."""
    keys = [(n, d) for n in sorted(engine.beam_nodes) for d in BEAM_DIRECTIONS]
    keys += [(p.node, d) for p in sorted(engine.point_masses, key=lambda p: p.node) for d in POINT_DIRECTIONS]
    return DofMap(tuple(keys))


@dataclass
class Assembly:
    """Global matrices and link tables of an engine (SI units).

    Attributes
    ----------
    M, K, C : ndarray
        Mass (kg), stiffness (N/m) and damping (N s/m) matrices; ``C`` holds
        the Rayleigh damping of each component and the spring dampers.
    G : dict
        Gyroscopic matrix per rad/s for each spool name.
    f_gravity : ndarray
        Consistent gravity load, N.
    dofs : DofMap
    bearings_linear : bool
        Whether the bearings are included in ``K`` as linear springs.
    """

    engine: Engine
    dofs: DofMap
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: dict
    f_gravity: np.ndarray
    bearings_linear: bool
    #: the stiffness (N/m) and mass (kg) each named part adds (components, point masses, springs and
    #: bearings as springs): ``K == sum(K_parts.values())``, ``M == sum(M_parts.values())``
    K_parts: dict = field(default_factory=dict, repr=False)
    M_parts: dict = field(default_factory=dict, repr=False)
    _mass_lu: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def solve_mass(self, rhs: np.ndarray) -> np.ndarray:
        """``M^-1 rhs`` (a vector or columns) by an LU factorization of ``M`` made on the first
        call and kept (``M`` is not changed after assembly)."""
        if self._mass_lu is None or self._mass_lu[0] is not self.M:
            from scipy.linalg import lu_factor

            self._mass_lu = (self.M, lu_factor(self.M, check_finite=False))
        from scipy.linalg import lu_solve

        return lu_solve(self._mass_lu[1], rhs, check_finite=False)

    def gyroscopic(self, spool_speeds: dict) -> np.ndarray:
        """``sum_s Omega_s G_s`` for the given spool speeds (rad/s)."""
        out = np.zeros_like(self.M)
        for name, omega in spool_speeds.items():
            out += omega * self.G[name]
        return out

    def translation_pair(self, node: int) -> np.ndarray:
        """Indices of the ``x`` and ``y`` DOFs of a node."""
        return self.dofs.indices([(node, "x"), (node, "y")])


def linear_bearing_matrices(assembly: "Assembly", spool_speeds: dict | None = None) -> tuple:
    """``(K, C)`` (N/m, N s/m) that the engine's linear bearings add to the structure at the given
    spool speeds (rad/s; ``None`` or a missing spool: standstill), each bearing's coefficients
    interpolated at its own spool's rpm (held at the table's ends outside it): what a linear
    analysis (modes, Campbell, Table 3's frequencies) adds to ``assembly.K`` and ``assembly.C``."""
    n = assembly.dofs.n
    K, C = np.zeros((n, n)), np.zeros((n, n))
    for lb in assembly.engine.linear_bearings:
        rpm = (spool_speeds or {}).get(lb.spool, 0.0) * 30.0 / np.pi
        add_link_matrices(assembly, K, C, lb.node_a, lb.node_b, *lb.coefficients_at(rpm))
    return K, C


def add_link_matrices(assembly: "Assembly", K: np.ndarray, C: np.ndarray, node_a: int, node_b: int | None,
                      k: np.ndarray, c: np.ndarray) -> None:
    """Add a link's 2x2 stiffness ``k`` (N/m) and damping ``c`` (N s/m), acting on the relative
    lateral motion of ``node_a`` against ``node_b`` (``None``: ground), to the full-DOF ``K`` and
    ``C``, in place."""
    ends = [(assembly.translation_pair(node_a), 1.0)]
    if node_b is not None:
        ends.append((assembly.translation_pair(node_b), -1.0))
    for ia, sa in ends:
        for ib, sb in ends:
            K[np.ix_(ia, ib)] += sa * sb * k
            C[np.ix_(ia, ib)] += sa * sb * c


def uncoupled_blocks(*matrices) -> list:
    """The sets of DOFs that none of ``matrices`` couples to each other (the connected components
    of their joint sparsity pattern), as sorted index arrays ordered by their first DOF."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    pattern = sum(np.abs(m) for m in matrices)
    n_blocks, labels = connected_components(sp.csr_matrix(pattern != 0), directed=False)
    return sorted((np.nonzero(labels == b)[0] for b in range(n_blocks)), key=lambda g: g[0])


def _scatter(target: np.ndarray, dof_idx: np.ndarray, local: np.ndarray) -> None:
    target[np.ix_(dof_idx, dof_idx)] += local


def assemble(engine: Engine, bearings_linear: bool = False, spring_overrides: dict | None = None) -> Assembly:
    """Assemble the global matrices of an engine.

    Parameters
    ----------
    engine : Engine
    bearings_linear : bool
        If true, each bearing is a linear spring (its ``linear_stiffness``)
        between rotor and outer ring, as in the paper's Section 3 and 4.2.1;
        otherwise bearings are nonlinear links and not part of ``K``.
    spring_overrides : dict, optional
        ``{spring_name: {"kx": .., "ky": .., "cx": .., "cy": ..}}`` replacing values.

    Returns
    -------
    Assembly
    """
    dofs = build_dofmap(engine)
    n = dofs.n
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    G = {s: np.zeros((n, n)) for s in engine.spools}

    disks_by_node = {d.node: d for d in engine.disks}
    K_parts, M_parts = {}, {}
    for comp in engine.components:
        Mc = np.zeros((n, n))
        Kc = np.zeros((n, n))
        for el in comp.elements:
            idx = dofs.indices(el.dofs)
            _scatter(Mc, idx, el.M())
            _scatter(Kc, idx, el.K())
            if comp.spool is not None:
                _scatter(G[comp.spool], idx, el.G())
        for node in comp.nodes:
            d = disks_by_node.get(node)
            if d is None:
                continue
            idx = dofs.indices(d.dofs)
            _scatter(Mc, idx, d.M())
            if comp.spool is not None:
                _scatter(G[comp.spool], idx, d.G())
        M += Mc
        K += Kc
        C += comp.rayleigh_alpha * Mc + comp.rayleigh_beta * Kc
        K_parts[comp.name], M_parts[comp.name] = Kc, Mc

    for p in engine.point_masses:
        Mp = np.zeros((n, n))
        _scatter(Mp, dofs.indices(p.dofs), p.M())
        M += Mp
        M_parts[engine.point_mass_names.get(p.node, f"point mass {p.node}")] = Mp

    springs = list(engine.springs)
    if spring_overrides:
        by_name = {s.name: s for s in springs}
        for name, vals in spring_overrides.items():
            if name not in by_name:
                raise KeyError(f"spring override {name!r}: no such spring; allowed: {', '.join(by_name)}")
            s = by_name[name]
            by_name[name] = Spring(nodes=s.nodes, name=s.name, **{**{"kx": s.kx, "ky": s.ky, "cx": s.cx, "cy": s.cy}, **vals})
        springs = [by_name[s.name] for s in springs]
    if bearings_linear:
        springs += [
            Spring(nodes=(b.rotor, b.ring), kx=b.linear_stiffness, ky=b.linear_stiffness, name=b.name)
            for b in engine.bearings
        ]
    for s in springs:
        idx = dofs.indices(s.dofs)
        Ks = np.zeros((n, n))
        _scatter(Ks, idx, s.K())
        K += Ks
        K_parts[s.name] = Ks
        _scatter(C, idx, s.C())

    f_gravity = np.zeros(n)
    if engine.gravity:
        field_ = np.zeros(n)
        gx, gy = engine.gravity_direction
        for i, (node, d) in enumerate(dofs.keys):
            if d == "x":
                field_[i] = gx
            elif d == "y":
                field_[i] = gy
        f_gravity = engine.gravity * (M @ field_)

    return Assembly(engine=engine, dofs=dofs, M=M, K=K, C=C, G=G, f_gravity=f_gravity,
                    bearings_linear=bearings_linear, K_parts=K_parts, M_parts=M_parts)
