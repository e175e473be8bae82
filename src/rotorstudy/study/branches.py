"""Periodic orbits of a case along speed by shooting, their stability and the located
stability changes (:mod:`rotorstudy.orbits` on :mod:`rotorstudy.solver.engine_orbits`), as a dataset and a table."""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..engine.kinematics import reference_spool
from ..engine.model import load_engine
from ..io import case_provenance, write_csv
from ..solver import build_system, case_from_dict
from ..solver.state import Record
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
    from ..solver.engine_orbits import EngineOrbits

    case = case_from_dict(dict(case_doc, name=name), name)
    engine = load_engine(case.engine_path, overrides=case.engine_overrides())
    system = build_system(case, float(rpms[0]), engine=engine)
    angles = np.zeros(len(system.omegas))  # the static start's: every settled start is whole forcing periods on
    orbits = EngineOrbits(case, angles, engine=engine, built=[system])
    state, verdict, _ = orbits.settled(float(rpms[0]))
    if state is None:
        raise ValueError(f"{name}: the periodic branch starts at {float(rpms[0]):g} rpm, where the time integration "
                         f"{verdict}")
    step = float(abs(rpms[1] - rpms[0])) if len(rpms) > 1 else 100.0
    options = ContinuationOptions(method=method, locate_tol=locate_tol, p_scale=step, ds=1.0, ds_max=2.0,
                                  shooting=ShootingOptions(multipliers=k, stall_updates=STALL_UPDATES))
    branch = continuation(orbits.problem(restart=method == "natural"), np.concatenate([state.q, state.v]), rpms,
                          options, name=case.name)
    points = branch.points
    pp, sections = _orbit_samples(case, engine, system, angles, points)
    verdict = [stability(pt.multipliers) if pt.converged else "not converged" for pt in points]
    settled = [orbits.settled_if_run(pt.parameter) for pt in points]
    sig = orbits.lyapunov_sigmas
    # the longer test where shooting and the settled state's exponent leave a speed undecided
    longer = [orbits.longer_test(pt.parameter) if st is not None and orbit_state(pt, v, st, sig) == ORBIT_STATES[4]
              else None for pt, v, st in zip(points, verdict, settled)]
    ds = _branch_dataset(points, verdict, settled, longer, pp, sections, orbits, list(case.record_nodes), k,
                         reference_spool(engine))
    ds.attrs.update(case_provenance(case, engine, {
        "study": name,
        "forcing_period_revolutions": float(system.forcing_period() or float("nan")),
        "steps_per_revolution": int(system.steps_per_revolution),
        "method": "shooting (Newton-GMRES) on the forcing-period map of the whole state from the settled "
                  f"time integration at the first speed; {method} continuation",
        "folds_rpm": " ".join(f"{f:.1f}" for f in branch.folds),
        "longer_lyapunov_revolutions": orbits.longer_revolutions,
        "longer_record_revolutions": orbits.longer_record_revolutions,
        "units": "SI; rpm for speeds"}))
    rows = [dict(rpm=c["parameter"], rpm_low=c["interval"][0], rpm_high=c["interval"][1], type=c["type"],
                 largest_multiplier_low=float(np.abs(c["multipliers_low"]).max()),
                 largest_multiplier_high=float(np.abs(c["multipliers_high"]).max()),
                 multipliers_high=" ".join(f"{m:.4g}" for m in c["multipliers_high"]), note=c.get("note", ""))
            for c in branch.changes]
    return ds, rows


def _orbit_samples(case, engine, system, angles, points) -> tuple:
    """``(peak_to_peak, sections)`` of each converged orbit of ``points`` at the recorded nodes:
    its peak-to-peak over one forcing period (speed, node, x/y) and its samples at the sweeps'
    Poincare section once per common period of the spools (NaN where shooting did not converge)."""
    from ..solver.engine_orbits import orbit_record

    nodes = list(case.record_nodes)
    dofs = [(nd, d) for nd in nodes for d in ("x", "y")]
    pp = np.full((len(points), len(nodes), 2), np.nan)
    n_common = _orbit_section_count(system)
    sections = np.full((len(points), n_common, len(nodes), 2), np.nan)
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
    return pp, sections


def _branch_dataset(points, verdict, settled, longer, pp, sections, orbits, nodes, k, spool) -> xr.Dataset:
    """The branch as a dataset (dimension ``rpm``): per orbit the shooting's outcome, the settled
    state's and the longer test's numbers, the multipliers, the state, the orbit's samples."""
    sig = orbits.lyapunov_sigmas
    ds_state = [orbit_state(pt, v, st, sig, lt) for pt, v, st, lt in zip(points, verdict, settled, longer)]
    mu = np.array([pt.multipliers for pt in points])
    rpms = np.array([pt.parameter for pt in points])
    ds = xr.Dataset(coords={
        "rpm": ("rpm", np.asarray(rpms, float), {"units": "rpm", "long_name": f"{spool} (reference spool) speed"}),
        "node": ("node", np.array(nodes)), "direction": ("direction", np.array(["x", "y"])),
        "multiplier": ("multiplier", np.arange(k), {"long_name": "rank by modulus"}),
    })
    ds["converged"] = ("rpm", np.array([pt.converged for pt in points], dtype=np.int8),
                       {"long_name": "shooting converged"})
    ds["restarted"] = ("rpm", np.array([pt.restarted for pt in points], dtype=np.int8),
                       {"long_name": "shot from the settled time integration at this speed, not from the branch"})
    lyap = [st or (None, "", None) for st in settled]
    ds["settled_verdict"] = ("rpm", np.array([v for _, v, _ in lyap], dtype=str),
                             {"long_name": "the settling test's verdict of the time integration at this speed "
                                           "(empty: not run, as in arclength continuation)"})
    ds["lyapunov_exponent"] = ("rpm", np.array([e.exponent if e else np.nan for *_, e in lyap]), {
        "units": "1/s", "long_name": "largest Lyapunov exponent of the settled state (exact tangent; NaN: not run)"})
    ds["lyapunov_standard_error"] = ("rpm", np.array([e.standard_error if e else np.nan for *_, e in lyap]), {
        "units": "1/s", "long_name": "its standard error over the windows"})
    strongest = [lt.strongest if lt else None for lt in longer]
    ds["longer_lyapunov_exponent"] = ("rpm", np.array([lt.lyapunov.exponent if lt else np.nan for lt in longer]), {
        "units": "1/s", "long_name": f"largest Lyapunov exponent over {orbits.longer_revolutions:g} revolutions in "
                                     f"{orbits.longer_windows} windows where neither shooting nor the first exponent "
                                     "decides (NaN: not run)"})
    ds["longer_lyapunov_standard_error"] = ("rpm", np.array([lt.lyapunov.standard_error if lt else np.nan
                                                             for lt in longer]), {"units": "1/s",
                                                                                  "long_name": "its standard error"})
    ds["off_harmonic_share"] = ("rpm", np.array([st[1].share if st else np.nan for st in strongest]), {
        "units": "1", "long_name": f"the largest share, over the recorded DOFs, of a displacement's power off the "
                                   f"forcing period's harmonics over {orbits.longer_record_revolutions:g} revolutions "
                                   "(the longer test; NaN: not run)"})
    ds["second_frequency"] = ("rpm", np.array([st[1].nu if st else np.nan for st in strongest]), {
        "units": "1", "long_name": "that DOF's strongest line off the harmonics: its distance to the nearest harmonic, "
                                   "in orders of the forcing frequency, in (0, 1/2]"})
    ds["second_frequency_resolution"] = ("rpm", np.array([st[1].resolution if st else np.nan for st in strongest]), {
        "units": "1", "long_name": "one spectral bin of the longer test's record, in orders of the forcing frequency"})
    ds["off_harmonic_dof"] = ("rpm", np.array([f"{st[0][0]}{st[0][1]}" if st else "" for st in strongest], dtype=str),
                              {"long_name": "the DOF (node and direction) of that line"})
    ds["note"] = ("rpm", np.array([pt.note for pt in points], dtype=str),
                  {"long_name": "what the settled start at this speed said (its verdict and exponent)"})
    ds["residual"] = ("rpm", np.array([pt.residual for pt in points]),
                      {"units": "1", "long_name": "max |Phi_T(x) - x| / scale at the end of shooting"})
    ds["flow_evaluations"] = ("rpm", np.array([pt.flow_evaluations for pt in points]),
                              {"units": "1", "long_name": "integrations over one forcing period (shooting)"})
    ds["tangent_products"] = ("rpm", np.array([pt.tangent_products for pt in points]), {
        "units": "1", "long_name": "products with the monodromy matrix by the exact tangent (shooting)"})
    ds["multiplier_modulus"] = (("rpm", "multiplier"), np.abs(mu), {"units": "1", "long_name": "|Floquet multiplier|"})
    ds["multiplier_argument"] = (("rpm", "multiplier"), np.angle(mu), {"units": "rad", "long_name": "arg of the multiplier"})
    ds["stable"] = ("rpm", np.array([v == "stable" for v in verdict], dtype=np.int8),
                    {"long_name": "all multipliers inside the unit circle (by 1e-3)"})
    ds["state"] = ("rpm", np.array(ds_state, dtype=str), {"long_name": "what is at this speed (orbit_state)"})
    ds["peak_to_peak"] = (("rpm", "node", "direction"), pp, {"units": "m", "long_name": "peak-to-peak over the orbit"})
    ds["poincare_common"] = (("rpm", "sample_common", "node", "direction"), sections, {
        "units": "m", "long_name": "the orbit at the Poincare section once per common period of the spools "
                                   "(the sweeps' section), over one forcing period"})
    return ds


#: shooting gives up when the residual has not halved over this many Newton updates in a row
#: (ShootingOptions.stall_updates): a chaotic flow has no fixed point to converge to
STALL_UPDATES = 3

#: the words of :func:`orbit_state`
ORBIT_STATES = ("stable periodic orbit", "unstable periodic orbit", "marginal periodic orbit",
                "chaotic: no periodic orbit attracts", "shooting did not converge", "diverged",
                "quasi-periodic: a second frequency, no orbit of the forcing period",
                "subharmonic or locked torus: a second frequency within a spectral bin of p/q of the forcing frequency")

#: the share of a recorded displacement's power off the forcing period's harmonics above which the
#: longer test calls a second frequency there (a periodic state of the forcing period has it at
#: rounding level; a strong harmonic's leakage through the Hann window gives about 1 %)
SECOND_FREQUENCY_SHARE = 0.05

#: the subharmonics the longer test names: p/q of the forcing frequency with q up to this
SUBHARMONIC_DENOMINATOR = 4


def orbit_state(point, stability_verdict: str, settled, sigmas: float, longer=None) -> str:
    """What a branch point says is at its speed (one of :data:`ORBIT_STATES`): the orbit and its
    stability where shooting converged; else, from the settled time integration there
    (:meth:`~rotorstudy.solver.engine_orbits.EngineOrbits.settled`, None if not run): divergence
    where it diverged, chaos where its largest Lyapunov exponent is positive beyond ``sigmas``
    standard errors (nothing was shot). Where neither decides, the longer test
    (:meth:`~rotorstudy.solver.engine_orbits.EngineOrbits.longer_test`, None if not run) may:
    chaos if its longer exponent is positive so; a subharmonic or a torus locked near it if a
    recorded node carries :data:`SECOND_FREQUENCY_SHARE` or more of its power off the forcing
    harmonics in a line within one spectral bin of ``p/q`` (``q <= SUBHARMONIC_DENOMINATOR``;
    the record cannot tell the two apart, nor does the branch shoot over q periods); quasi-periodic if it
    does so in a line away from them while the exponent is zero within ``sigmas`` errors (a
    torus: a negative exponent with such a line is a transient still decaying). Else that
    shooting did not converge."""
    if point.converged:
        return f"{stability_verdict} periodic orbit"
    if settled is not None:
        state, _, lyap = settled
        if state is None:
            return ORBIT_STATES[5]
        if lyap.positive(sigmas):
            return ORBIT_STATES[3]
    if longer is not None:
        lyap = longer.lyapunov
        if lyap.positive(sigmas):
            return ORBIT_STATES[3]
        _, line = longer.strongest
        if line.share >= SECOND_FREQUENCY_SHARE:
            if line.near_fraction(SUBHARMONIC_DENOMINATOR) is not None:
                return ORBIT_STATES[7]
            if lyap.exponent >= -sigmas * lyap.standard_error:
                return ORBIT_STATES[6]
    return ORBIT_STATES[4]


def branch_points(branch: xr.Dataset, speed_factor: float = 1.0, sweep: xr.Dataset | None = None) -> list:
    """Each speed of a branch dataset (:func:`periodic_branch`) as ``{"rpm": speed x
    speed_factor, "state": what is there, with its numbers}``: the orbit's stability and
    largest multiplier, or the chaos and its Lyapunov exponent (for
    :func:`rotorstudy.comparison.route_rows`). With the study's ``sweep``, a chaotic speed whose
    recorded nodes the sweep calls periodic is named as the sweep and the orbit-state table
    name it (:func:`full_state`: periodic at the recorded nodes, irregular in the full state):
    one story per speed."""
    steps = branch.attrs.get("steps_per_revolution", "")
    out = []
    for i, rpm in enumerate(branch["rpm"].values):
        state = str(branch["state"].values[i]) if "state" in branch else ""
        labels = sweep_node_labels(sweep, rpm) if sweep is not None and state.startswith("chaotic") else []
        if _periodic_nodes(labels):
            state = full_state(state, labels)
        if bool(branch["converged"].values[i]):
            state += f" (|mu|max {float(branch['multiplier_modulus'].values[i].max()):.3g})"
        elif "longer_lyapunov_exponent" in branch and np.isfinite(branch["longer_lyapunov_exponent"].values[i]):
            state += f" ({_longer_words(branch, i)} at {steps} steps per revolution)"
        elif "lyapunov_exponent" in branch and np.isfinite(branch["lyapunov_exponent"].values[i]):
            state += (f" (largest Lyapunov exponent {float(branch['lyapunov_exponent'].values[i]):.3g} +- "
                      f"{float(branch['lyapunov_standard_error'].values[i]):.2g} 1/s at {steps} steps per revolution)")
        out.append(dict(rpm=float(rpm) * speed_factor, state=state))
    return out


def sweep_node_labels(sweep: xr.Dataset, rpm: float) -> list:
    """The sweep's regime label of each recorded node at ``rpm`` on its first branch,
    ``["node 5: period-1", ...]`` (empty where the sweep has no such speed)."""
    from ..analysis.regimes import REGIMES

    if float(rpm) not in set(sweep["rpm"].values.tolist()):
        return []
    codes = sweep["regime_code"].isel(branch=0).sel(rpm=float(rpm))
    return [f"node {int(nd)}: {REGIMES[int(codes.sel(node=nd))]}" for nd in codes["node"].values]


def _periodic_nodes(labels: list) -> bool:
    return bool(labels) and all("period-" in lab for lab in labels)


def full_state(state: str, labels: list) -> str:
    """What a branch speed's ``state`` (:data:`ORBIT_STATES`) and the sweep's node ``labels``
    (:func:`sweep_node_labels`) say together of the whole state: where the sweep calls the
    nodes periodic but the full state's largest Lyapunov exponent is positive, the sweep's
    ``periodic_at_nodes`` in its words (the outer rings rattling in their clearance)."""
    from ..analysis.regimes import VERDICT_WORDS

    if state.startswith("chaotic"):
        return (f"{VERDICT_WORDS['periodic_at_nodes']} (chaotic: its exponent positive)" if _periodic_nodes(labels)
                else "chaotic")
    if state.endswith("periodic orbit"):
        return "periodic"
    if state == "diverged":
        return "diverged"
    if state == ORBIT_STATES[6]:
        return "quasi-periodic (a torus): a second frequency, the exponent zero within its error"
    if state == ORBIT_STATES[7]:
        return ("a line at p/q of the forcing frequency to the record's resolution: a motion periodic over q forcing "
                "periods or a torus locked near it (not shot over q periods)")
    return "unknown: shooting did not converge and the exponent is not positive beyond its error"


def _longer_words(branch: xr.Dataset, i: int) -> str:
    """The longer test's numbers at branch point ``i``, in words."""
    a = {k: f"{float(branch.attrs[k]):g}" if k in branch.attrs else "?"
         for k in ("longer_lyapunov_revolutions", "longer_record_revolutions")}
    value = {k: float(branch[k].values[i]) for k in ("longer_lyapunov_exponent", "longer_lyapunov_standard_error",
                                                      "off_harmonic_share", "second_frequency",
                                                      "second_frequency_resolution")}
    return (f"longer test: largest Lyapunov exponent {value['longer_lyapunov_exponent']:.3g} +- "
            f"{value['longer_lyapunov_standard_error']:.2g} 1/s over {a['longer_lyapunov_revolutions']} "
            f"revolutions; {100 * value['off_harmonic_share']:.3g} % of node {branch['off_harmonic_dof'].values[i]}'s "
            f"power off the forcing harmonics over {a['longer_record_revolutions']} revolutions, its strongest "
            f"line {value['second_frequency']:.3f} +- {value['second_frequency_resolution']:.3f} forcing orders from a "
            "harmonic")


ORBIT_STATE_FIELDS = ["rpm", "state", "largest_multiplier", "lyapunov_per_s", "lyapunov_standard_error",
                      "longer_lyapunov_per_s", "longer_lyapunov_standard_error", "off_harmonic_share",
                      "second_frequency", "settled_verdict", "sweep_regimes", "full_state", "note"]


def orbit_state_rows(branch: xr.Dataset, sweep: xr.Dataset | None = None) -> list:
    """Per speed of a branch dataset (:func:`periodic_branch`): what is there, its numbers, the
    sweep's regime label at each recorded node at that speed (its first branch), and what that
    says of the whole state: where the sweep calls the nodes periodic but the full state's
    largest Lyapunov exponent is positive, the sweep's ``periodic_at_nodes`` in its words
    (:data:`~rotorstudy.analysis.regimes.VERDICT_WORDS`; the outer rings rattling in their clearance)."""
    rows = []
    for i, rpm in enumerate(branch["rpm"].values):
        labels = sweep_node_labels(sweep, rpm) if sweep is not None else []
        state = str(branch["state"].values[i])
        whole = full_state(state, labels)
        mu = branch["multiplier_modulus"].values[i]
        rows.append(dict(rpm=float(rpm), state=state,
                         largest_multiplier=float(np.nanmax(mu)) if np.isfinite(mu).any() else float("nan"),
                         lyapunov_per_s=float(branch["lyapunov_exponent"].values[i]),
                         lyapunov_standard_error=float(branch["lyapunov_standard_error"].values[i]),
                         **{k: float(branch[v].values[i]) if v in branch else float("nan") for k, v in (
                             ("longer_lyapunov_per_s", "longer_lyapunov_exponent"),
                             ("longer_lyapunov_standard_error", "longer_lyapunov_standard_error"),
                             ("off_harmonic_share", "off_harmonic_share"), ("second_frequency", "second_frequency"))},
                         settled_verdict=str(branch["settled_verdict"].values[i]), sweep_regimes="; ".join(labels),
                         full_state=whole, note=str(branch["note"].values[i])))
    return rows


def write_orbit_state_table(path, branch: xr.Dataset, sweep: xr.Dataset | None, study: str) -> None:
    """:func:`orbit_state_rows` as CSV, under a header that says how each column was found."""
    steps = branch.attrs.get("steps_per_revolution", "?")
    write_csv(path, orbit_state_rows(branch, sweep), ORBIT_STATE_FIELDS, [
        f"what is at each speed of the periodic branch of {study} (rpm of the reference spool), at {steps} time steps "
        "per revolution: the orbit by shooting and its largest Floquet multiplier, or, where the branch's orbit did "
        "not converge, the settled time integration from the static equilibrium and its largest Lyapunov exponent "
        "(exact tangent; positive beyond 3 standard errors: chaotic, nothing shot)",
        "sweep_regimes: the study's sweep at that speed (its own step); full_state: what both say of the whole state"])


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
