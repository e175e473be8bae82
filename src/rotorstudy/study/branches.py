"""Periodic orbits of a case along speed by shooting, their stability and the located
stability changes (:mod:`rotorstudy.orbits` on :mod:`rotorstudy.solver.engine_orbits`), as a dataset and a table."""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..engine.kinematics import reference_spool
from ..engine.model import load_engine
from ..io import case_provenance, write_csv
from ..solver import build_system, case_from_dict, run_operating_point
from ..solver.simulate import Record
from .sweep import section_samples

def periodic_branch(case_doc: dict, rpms, name: str = "branch", locate_tol: float = 10.0, k: int = 6,
                    method: str = "natural"):
    """The periodic orbits of a case along speed by shooting (:func:`rotorstudy.orbits.continuation`),
    with their stability and every stability change between grid speeds located to
    ``locate_tol`` rpm and typed.

    Starts from the settled time integration at ``rpms[0]`` (its section: where it ended) and
    continues orbit to orbit: ``natural``, at each speed of ``rpms``; ``arclength``, by
    pseudo-arclength over their range (through folds; the dataset's ``rpm`` is then each orbit's
    speed in branch order, and its ``folds_rpm`` attribute where the branch turns). Returns ``(dataset, changes)``: the dataset has per speed the
    shooting's convergence and residual, the multipliers' moduli and arguments, the verdict and
    the orbit's peak-to-peak at the recorded nodes; ``changes`` one dict per located change.
    """
    from ..orbits import ContinuationOptions, ShootingOptions, continuation, stability
    from ..solver.engine_orbits import engine_problem, orbit_record

    case = case_from_dict(dict(case_doc, name=name), name)
    engine = load_engine(case.engine_path, overrides=case.engine_overrides())
    system = build_system(case, float(rpms[0]), engine=engine)
    _, state = run_operating_point(system)
    angles = state.angles.copy()
    step = float(abs(rpms[1] - rpms[0])) if len(rpms) > 1 else 100.0
    options = ContinuationOptions(method=method, locate_tol=locate_tol, p_scale=step, ds=1.0, ds_max=2.0,
                                  shooting=ShootingOptions(multipliers=k))
    branch = continuation(engine_problem(case, angles, engine=engine), np.concatenate([state.q, state.v]), rpms,
                          options, name=case.name)
    points, changes = branch.points, branch.changes
    rpms = np.array([pt.parameter for pt in points])
    nodes = list(case.record_nodes)
    dofs = [(nd, d) for nd in nodes for d in ("x", "y")]
    pp = np.full((len(rpms), len(nodes), 2), np.nan)
    n_common = _orbit_section_count(system)
    sections = np.full((len(rpms), n_common, len(nodes), 2), np.nan)
    like = None
    for i, pt in enumerate(points):
        if not pt.converged:
            continue
        like = build_system(case, pt.parameter, engine=engine, like=like)
        q, v = orbit_record(like, angles, pt.x, dofs, velocities=True)
        pp[i] = np.ptp(q, axis=0).reshape(len(nodes), 2)
        t = like.dt * np.arange(1, len(q) + 1)
        rec = Record(t=t, dofs=dofs, q=q, v=v, t_start=0.0, angles_start=np.asarray(angles, float),
                     newton_per_step=float("nan"), eps_peak=float("nan"))
        if "common" in like.sections():
            sections[i] = section_samples(like, rec, n_common)["common"].reshape(n_common, len(nodes), 2)
    mu = np.array([pt.multipliers for pt in points])
    verdict = [stability(pt.multipliers) if pt.converged else "not converged" for pt in points]
    ds = xr.Dataset(coords={
        "rpm": ("rpm", np.asarray(rpms, float), {"units": "rpm",
                                                 "long_name": f"{reference_spool(engine)} (reference spool) speed"}),
        "node": ("node", np.array(nodes)), "direction": ("direction", np.array(["x", "y"])),
        "multiplier": ("multiplier", np.arange(k), {"long_name": "rank by modulus"}),
    })
    ds["converged"] = ("rpm", np.array([pt.converged for pt in points], dtype=np.int8),
                       {"long_name": "shooting converged"})
    ds["residual"] = ("rpm", np.array([pt.residual for pt in points]),
                      {"units": "1", "long_name": "max |Phi_T(x) - x| / scale at the end of shooting"})
    ds["flow_evaluations"] = ("rpm", np.array([pt.flow_evaluations for pt in points]),
                              {"units": "1", "long_name": "integrations over one forcing period"})
    ds["multiplier_modulus"] = (("rpm", "multiplier"), np.abs(mu), {"units": "1", "long_name": "|Floquet multiplier|"})
    ds["multiplier_argument"] = (("rpm", "multiplier"), np.angle(mu), {"units": "rad", "long_name": "arg of the multiplier"})
    ds["stable"] = ("rpm", np.array([v == "stable" for v in verdict], dtype=np.int8),
                    {"long_name": "all multipliers inside the unit circle (by 1e-3)"})
    ds["peak_to_peak"] = (("rpm", "node", "direction"), pp, {"units": "m", "long_name": "peak-to-peak over the orbit"})
    ds["poincare_common"] = (("rpm", "sample_common", "node", "direction"), sections, {
        "units": "m", "long_name": "the orbit at the Poincare section once per common period of the spools "
                                   "(the sweeps' section), over one forcing period"})
    ds.attrs.update(case_provenance(case, engine, {
        "study": name,
        "forcing_period_revolutions": float(system.forcing_period() or float("nan")),
        "method": "shooting (Newton-GMRES) on the forcing-period map of the whole state from the settled "
                  f"time integration at the first speed; {method} continuation",
        "folds_rpm": " ".join(f"{f:.1f}" for f in branch.folds),
        "units": "SI; rpm for speeds"}))
    rows = [dict(rpm=c["parameter"], rpm_low=c["interval"][0], rpm_high=c["interval"][1], type=c["type"],
                 largest_multiplier_low=float(np.abs(c["multipliers_low"]).max()),
                 largest_multiplier_high=float(np.abs(c["multipliers_high"]).max()),
                 multipliers_high=" ".join(f"{m:.4g}" for m in c["multipliers_high"]), note=c.get("note", ""))
            for c in changes]
    return ds, rows


def _orbit_section_count(system) -> int:
    """Sections once per common period of the spools in one forcing period (1 if none)."""
    common, forcing = system.spool_period(), system.forcing_period()
    if common is None or forcing is None:
        return 1
    return max(1, int(round(float(forcing / common))))


BIFURCATION_FIELDS = ["rpm", "rpm_low", "rpm_high", "type", "largest_multiplier_low", "largest_multiplier_high",
                      "multipliers_high", "note"]


def write_bifurcation_table(path, rows: list, branch: xr.Dataset, study: str, locate_tol: float) -> None:
    """The stability changes of :func:`periodic_branch` as CSV, under a header that says how
    they were found and how many of the branch's orbits converged."""
    rpm = branch["rpm"].values
    grid = f" between grid speeds {abs(rpm[1] - rpm[0]):g} rpm apart" if len(rpm) > 1 else ""
    write_csv(path, rows, BIFURCATION_FIELDS,
              [f"stability changes of the periodic orbits of {study} (rpm of the reference spool), located to "
               f"{locate_tol:g} rpm{grid}; rotorstudy.orbits (Newton-GMRES shooting, Floquet multipliers)",
               f"{int(branch['converged'].sum())} of {len(rpm)} orbits converged"])
