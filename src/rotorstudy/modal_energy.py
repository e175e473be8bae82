"""Where a mode lives: the strain and kinetic energy of each part of the engine in each mode.

For a mode ``q(t) = Re(phi exp(lambda t))`` of ``M q'' + D q' + K q = 0`` (``D``: damping and
gyroscopic terms, ``K``: the assembled structure plus the links' tangent at the static
equilibrium), the strain energy a part with stiffness ``K_p`` holds, averaged over a cycle, is
``phi^H K_p phi / 4`` and its kinetic energy ``|lambda|^2 phi^H M_p phi / 4``. The parts are the
components (shafts, housings, casing), the point masses (outer rings, housings' lumped masses),
every named spring (squirrel cages, struts, mounts) and every link (the bearing contacts
linearised over the cage, a linear bearing, a closed rub); ``K = sum K_p`` and ``M = sum M_p``, so
the shares of a mode add up to one. An SFD adds damping, no stiffness: its share of a mode is the
journal's motion relative to its housing, reported beside the energies.

A reader designing SFDs needs exactly this: an SFD damps a mode in proportion to how much its
journal moves in it, which the strain share of its squirrel cage measures.
"""
from __future__ import annotations

import numpy as np

#: modes above this frequency are left out of the tables (the engine's operating range is below)
MAX_MODE_HZ = 400.0


def link_parts(system, lin) -> dict:
    """``name -> (kind, K_p)``: the stiffness each link adds at the static equilibrium (full DOFs)."""
    from .forces.links import KIND_NAMES

    B = system.B
    out = {}
    for l, name in enumerate(system.links.names):
        k = lin.k_links[l]
        if np.any(k != 0.0):
            Bl = B[:, 2 * l:2 * l + 2]
            out[name] = (KIND_NAMES[int(system.links.kinds[l])], Bl @ k @ Bl.T)
    return out


def structure_parts(assembly) -> dict:
    """``name -> (kind, K_p)`` of the assembled structure: each component and each spring."""
    components = {c.name for c in assembly.engine.components}
    return {name: ("component" if name in components else "spring", K) for name, K in assembly.K_parts.items()}


def modes(M, K, D, max_hz: float = MAX_MODE_HZ) -> tuple:
    """The modes with ``0 < Im lambda <= 2 pi max_hz``, by frequency: ``(lambda, phi)`` with
    ``phi`` the displacement part of each right eigenvector (columns)."""
    from .solver.linearised import first_order_matrix

    n = len(M)
    lam, vec = np.linalg.eig(first_order_matrix(M, K, D))
    keep = (lam.imag > 1e-6) & (lam.imag <= 2 * np.pi * max_hz)
    order = np.argsort(lam.imag[keep])
    return lam[keep][order], vec[:n, keep][:, order]


def whirl(phi_x: complex, phi_y: complex) -> float:
    """Sense of a node's whirl in a mode ``Re((phi_x, phi_y) exp(i w t))``, from -1 (backward)
    to +1 (forward, with the spin about +z): ``(|f|^2 - |b|^2) / (|f|^2 + |b|^2)`` of the
    forward and backward circular parts ``(phi_x -+ i phi_y) / 2``."""
    f = abs(phi_x + 1j * phi_y) ** 2
    b = abs(phi_x - 1j * phi_y) ** 2
    return float((f - b) / (f + b)) if f + b > 0 else 0.0


def mode_energy_rows(label: str, M, K, D, K_parts: dict, M_parts: dict, dofs, nodes: list, ref_node: int,
                     sfd_pairs: dict | None = None, max_hz: float = MAX_MODE_HZ, distinct: bool = False) -> list:
    """One row per mode: frequency (Hz), damping ratio, whirl at ``ref_node``, the strain share of
    every part of ``K_parts`` (``name -> (kind, K_p)``), the kinetic share of every part of
    ``M_parts``, each of ``nodes``' amplitude relative to the largest of them, and each SFD's
    journal motion relative to its housing (``sfd_pairs``: name -> (ring, housing) nodes)
    relative to ``ref_node``'s. ``distinct``: one row per repeated frequency (an axisymmetric
    engine at standstill has each mode twice, in x and in y)."""
    lam, phi = modes(M, K, D, max_hz)
    if distinct:
        keep = [0] + [j for j in range(1, len(lam)) if lam[j].imag - lam[j - 1].imag > 1e-7 * lam[j].imag]
        lam, phi = lam[keep], phi[:, keep]
    pair = lambda node: dofs.indices([(node, "x"), (node, "y")])  # noqa: E731
    rows = []
    for j, lj in enumerate(lam):
        p = phi[:, j]
        strain = {name: float(np.real(np.conj(p) @ Kp @ p)) / 4 for name, (_, Kp) in K_parts.items()}
        kinetic = {name: abs(lj) ** 2 * float(np.real(np.conj(p) @ Mp @ p)) / 4 for name, Mp in M_parts.items()}
        total_v, total_t = sum(strain.values()), sum(kinetic.values())
        ix, iy = pair(ref_node)
        amp = {n: float(np.linalg.norm(p[pair(n)])) for n in nodes}
        top = max(amp.values()) or 1.0
        row = dict(configuration=label, mode=j + 1, frequency_hz=float(lj.imag) / (2 * np.pi),
                   damping_ratio=float(-lj.real / abs(lj)), whirl=whirl(p[ix], p[iy]),
                   strain_energy_total_J=total_v, kinetic_energy_total_J=total_t)
        row.update({f"strain_{name}": v / total_v for name, v in strain.items()})
        row.update({f"kinetic_{name}": v / total_t for name, v in kinetic.items()})
        row.update({f"amplitude_node{n}": a / top for n, a in amp.items()})
        ref = amp.get(ref_node) or float(np.linalg.norm(p[pair(ref_node)])) or 1.0
        for name, (ring, housing) in (sfd_pairs or {}).items():
            rel = p[pair(ring)] - (p[pair(housing)] if housing is not None else 0.0)
            row[f"sfd_journal_{name}"] = float(np.linalg.norm(rel)) / ref
        rows.append(row)
    return rows


def strain_summary(row: dict, top: int = 4) -> str:
    """The largest strain shares of a mode row, as ``name 41 %, ...``."""
    shares = sorted(((k[len("strain_"):], v) for k, v in row.items()
                     if k.startswith("strain_") and not k.startswith("strain_energy")), key=lambda kv: -kv[1])
    return ", ".join(f"{k} {100 * v:.0f} %" for k, v in shares[:top])


def system_mode_rows(label: str, system, lin, nodes: list, ref_node: int, max_hz: float = MAX_MODE_HZ) -> list:
    """:func:`mode_energy_rows` of the engine linearised at the static equilibrium of ``system``
    (its speed's gyroscopic terms; the full model, whose assembly has its parts)."""
    a = system.assembly
    if not a.K_parts:
        raise ValueError(f"{system.describe()}: a reduced model has no per-part matrices; use the full model")
    parts = {**structure_parts(a), **link_parts(system, lin)}
    sfds = {s.name: (s.ring, s.housing) for s in system.engine.sfds
            if s.name in set(system.links.names)}
    return mode_energy_rows(label, a.M, a.K + lin.K, system.Ct + lin.C, parts, a.M_parts, a.dofs, nodes, ref_node,
                            sfds, max_hz)


def unbalance_mode_contributions(system, lin, spool: str, node: int, max_hz: float | None = MAX_MODE_HZ) -> tuple:
    """The ``y`` phasor (m) of ``node`` that each mode contributes to the linearised engine's
    steady response to ``spool``'s unbalances at the system's speed: ``(lambda, terms)``, the
    modes of :func:`modes` in its order (``max_hz=None``: every eigenvalue, whose terms add up to
    the response).

    With the state ``z = (q, q')``, ``z' = A z + b e^(i w t)``, the response is
    ``sum_j v_j (u_j^H b) / ((i w - lambda_j) u_j^H v_j)`` over the right and left eigenvectors
    ``v_j``, ``u_j`` of ``A``; the sum runs over all of them, and this returns the terms of the
    modes with ``0 < Im lambda <= 2 pi max_hz``. Two modes of nearly one frequency are told
    apart by how much the unbalance drives each at the node, not by their frequencies.
    """
    import scipy.linalg

    from .solver.linearised import state_matrix, unbalance_load

    a = system.assembly
    names = list(system.engine.spools)
    if spool not in {names[sp] for sp in system.exc_spool}:
        raise ValueError(f"{system.describe()}: no unbalance on spool {spool!r}")
    w = float(system.omegas[names.index(spool)])
    lam, left, right = scipy.linalg.eig(state_matrix(system, lin), left=True, right=True)
    b = np.concatenate([np.zeros(system.n, complex), np.linalg.solve(a.M, unbalance_load(system, spool, w))])
    iy = a.dofs.indices([(node, "y")])[0]
    if max_hz is not None:
        keep = (lam.imag > 1e-6) & (lam.imag <= 2 * np.pi * max_hz)
        order = np.argsort(lam.imag[keep])
        lam, left, right = lam[keep][order], left[:, keep][:, order], right[:, keep][:, order]
    norm = np.einsum("ij,ij->j", left.conj(), right)
    return lam, right[iy] * (left.conj().T @ b) / ((1j * w - lam) * norm)


def driven_mode(system, lin, rows: list, spool: str, node: int) -> dict:
    """The mode row (of :func:`system_mode_rows` for the same system) that contributes most to
    ``node``'s response to ``spool``'s unbalance (:func:`unbalance_mode_contributions`); the row
    is the one of that eigenvalue's frequency (the two come from separate eigen-solves)."""
    lam, terms = unbalance_mode_contributions(system, lin, spool, node)
    if len(terms) != len(rows):
        raise ValueError(f"{system.describe()}: {len(terms)} modes against {len(rows)} rows")
    f = float(lam[int(np.argmax(np.abs(terms)))].imag) / (2 * np.pi)
    return min(rows, key=lambda r: abs(r["frequency_hz"] - f))


def mode_shape(system, lin, mode: int, max_hz: float = MAX_MODE_HZ) -> dict:
    """A mode's forward-whirl amplitude ``|phi_x + i phi_y| / 2`` along each component and at
    every point mass: ``name -> (z (m), amplitude)``, relative to the largest (``mode`` counts
    from 1, as in :func:`mode_energy_rows`)."""
    a = system.assembly
    _, phi = modes(a.M, a.K + lin.K, system.Ct + lin.C, max_hz)
    p = phi[:, mode - 1]
    engine = system.engine

    def forward(node):
        ix, iy = a.dofs.indices([(node, "x"), (node, "y")])
        return abs(p[ix] + 1j * p[iy]) / 2

    out = {c.name: (np.asarray(c.z, float), np.array([forward(n) for n in c.nodes])) for c in engine.components}
    for pm in engine.point_masses:
        out[engine.point_mass_names.get(pm.node, str(pm.node))] = (np.array([engine.node_z.get(pm.node, np.nan)]),
                                                                   np.array([forward(pm.node)]))
    top = max(float(np.max(v)) for _, v in out.values()) or 1.0
    return {k: (z, v / top) for k, (z, v) in out.items()}


def table3_rows(engine_path, nodes: list, ref_node: int) -> list:
    """The modes of the Table 3 configuration (standstill, bearings as their linear springs,
    undamped), one row per distinct frequency."""
    from .linear import linear_assembly

    a = linear_assembly(engine_path)
    return mode_energy_rows("table3 (standstill, rigid bearings)", a.M, a.K, np.zeros_like(a.M), structure_parts(a),
                            a.M_parts, a.dofs, nodes, ref_node, distinct=True)


def excited_critical_modes(engine, case_keys: dict, filename: str, critical: list, nodes: list) -> list:
    """For each ``(node, spool, spool_rpm)`` of ``critical``: the linearised engine of the
    critical-speed case at that speed, its mode rows and the mode the spool's unbalance drives
    there (the one that contributes most to the node's response, :func:`driven_mode`):
    ``(system, lin, rows, mode row)``."""
    from .calibration import critical_speed_system
    from .engine.kinematics import RPM, spool_speeds
    from .solver import build_system
    from .solver.linearised import linearised_links

    base = critical_speed_system(engine, case_keys, filename)
    per = {s: w / RPM for s, w in spool_speeds(engine, 1.0, base.case.speed_ratio).items()}
    out = []
    for node, spool, spool_rpm in critical:
        system = build_system(base.case, float(spool_rpm) / per[spool], engine=engine)
        lin = linearised_links(system)
        rows = system_mode_rows(f"linearised engine at {spool} {spool_rpm:.0f} rpm (node {node} critical)", system,
                                lin, nodes, int(node))
        out.append((system, lin, rows, driven_mode(system, lin, rows, spool, int(node))))
    return out


def ground_spring_share(row: dict, engine) -> float:
    """Strain share of a mode row held by the springs to ground (the engine's mounts)."""
    return float(sum(row.get(f"strain_{s.name}", 0.0) for s in engine.springs if s.nodes[1] is None))


def critical_mode_rows(engine_path, critical_rows: list, nodes: list) -> tuple:
    """The linearised engine of the critical-speed case (the engine file's ``calibration.
    critical_speeds``) at each linearised critical speed: ``(mode rows, columns per critical
    row, (title, mode_shape) per critical row)``; the columns name the mode the critical speed is
    (the one that contributes most to the node's response there, :func:`driven_mode`):
    frequency, whirl, damping ratio, its largest strain shares."""
    from pathlib import Path

    from .calibration import critical_targets
    from .engine import load_engine
    from .yamlio import load_yaml

    doc = load_yaml(Path(engine_path).read_bytes())
    engine = load_engine(engine_path)
    _, keys, _ = critical_targets(doc.get("calibration", {}))
    found = excited_critical_modes(engine, keys, str(engine_path),
                                   [(c["node"], c["spool"], float(c["linearised_rpm"])) for c in critical_rows], nodes)
    all_rows, columns, shapes = [], [], []
    for c, (system, lin, rows, m) in zip(critical_rows, found):
        all_rows += rows
        columns.append(dict(mode_frequency_hz=round(m["frequency_hz"], 2), mode_whirl=round(m["whirl"], 3),
                            mode_damping_ratio=round(m["damping_ratio"], 5), mode_strain_shares=strain_summary(m)))
        shapes.append((f"node {c['node']} critical ({c['spool']} {c['linearised_rpm']:.0f} rpm): "
                       f"{m['frequency_hz']:.1f} Hz, zeta {m['damping_ratio']:.4f}; {strain_summary(m, 3)}",
                       mode_shape(system, lin, m["mode"])))
    return all_rows, columns, shapes
