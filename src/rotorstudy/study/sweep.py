"""A sweep: a chunk of speeds run with continuation to their steady states, the regime
indicators of every recorded node, and the chunk's dataset (variables declared once in
:data:`rotorstudy.io.SWEEP_VARIABLES`); the single operating points that the CLI and the
workflow's single-speed scripts share.
"""
from __future__ import annotations

import json
import time

import numpy as np
import xarray as xr

from ..analysis.regimes import (REGIMES, VERDICTS, classify, incommensurate_peaks, lyapunov_flow, poincare_period,
                               refined_verdict, zero_one_test)
from ..analysis.signals import amplitude_spectrum, peak_to_peak, poincare_section
from ..engine.kinematics import RPM, reference_spool, spool_speeds
from ..engine.model import load_engine
from ..io import (LEAST_STEPS, SETTLING_VARIABLES, SWEEP_VARIABLES, WORK_COUNTS, case_provenance, operating_point_dataset,
                  sweep_variable)
from ..solver import (SimulationError, build_system, case_from_dict, restart_state, run_operating_point,
                      section_clocks, start_state)
from ..solver.schemes import time_scheme
from ..solver.state import State
from ..solver.steady_state import forcing_period_revolutions, record_lengths
from ..solver.stepping import advance

REGIME_DEFAULTS = {"rel_tol": 0.02, "floor_rel": 1e-3, "k_chaos": 0.8, "samples_per_revolution": 4}


def classifier_section(system) -> tuple:
    """The Poincare samples the period test runs on: ``(section label, samples per forcing period)``.

    The section once per common period of the spools when the forcing period
    is a whole number of those (``T_F / T_c`` samples per forcing period, each
    compared with its like one or more forcing periods later), else the section
    once per forcing period; ``(None, 0)`` when the forcing has no period within
    reach (then no period is claimed).
    """
    t_f = forcing_period_revolutions(system)
    if not np.isfinite(t_f):
        return None, 0
    common = system.spool_period()
    if common is not None:
        ratio = t_f / float(common)
        if abs(ratio - round(ratio)) < 1e-9:
            return "common", int(round(ratio))
    return "forcing", 1


def regime_indicators(t, q, section, stride, f0, steps_per_revolution, settings, n_max) -> dict:
    """Regime indicators of one node at one speed (see :mod:`rotorstudy.analysis.regimes`).

    ``q`` is the node's (x, y) history (m); ``section`` its Poincare samples,
    ``stride`` of them per forcing period (NaN-padded; ``None`` or ``stride`` 0:
    the forcing has no period and no period is tested); ``f0`` the forcing
    frequency (Hz; the reference spool's when there is no forcing period);
    periods up to ``n_max`` forcing periods are tested.
    """
    scale = float(np.max(np.ptp(q, axis=0)))
    if section is not None and stride:
        period, spread = poincare_period(section, scale, settings["rel_tol"], n_max=n_max, stride=stride)
    else:
        period, spread = 0, float("nan")
    f, amp = amplitude_spectrum(t, q[:, 1])
    peaks = incommensurate_peaks(f, amp, f0, settings["floor_rel"])
    stride_t = max(1, steps_per_revolution // int(settings["samples_per_revolution"]))
    k01 = zero_one_test(q[::stride_t, 1])
    label = classify(period, k01, k_chaos=settings["k_chaos"])
    return {"poincare_period": period, "poincare_spread": spread, "incommensurate_peaks": peaks,
            "zero_one_K": k01, "regime_code": REGIMES.index(label)}


#: the highest order of the reference spool's speed kept in a sweep's spectra (the blade
#: passing of the paper's rub, 20x, is above; the VC orders 6.75 and 7.2 and their sidebands below)
SPECTRUM_MAX_ORDER = 12.0


def order_spectrum(t: np.ndarray, y: np.ndarray, f_ref: float, max_order: float = SPECTRUM_MAX_ORDER):
    """Amplitude spectra of the columns of ``y`` against orders of ``f_ref`` (Hz), up to
    ``max_order``: ``(orders, amplitude)`` with amplitude of shape (orders, columns). The
    record is whole forcing periods, so the orders are the same at every speed of a sweep."""
    amps = []
    for j in range(y.shape[1]):
        f, a = amplitude_spectrum(t, y[:, j])
        amps.append(a)
    orders = f / f_ref
    keep = orders <= max_order + 1e-9
    return orders[keep], np.stack(amps, axis=1)[keep]


def whirl_direction(q: np.ndarray, v: np.ndarray) -> float:
    """Sense of a node's whirl about its mean position, from -1 (backward) to +1 (forward).

    ``mean(x vy - y vx) / mean(|r| |v|)`` with ``(x, y)`` the displacement from the
    mean and ``(vx, vy)`` the velocity: +1 for a circular orbit in the sense of the
    spin (+z), -1 against it, near 0 for a straight-line or irregular one.
    """
    r = q - q.mean(axis=0)
    num = np.mean(r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0])
    den = np.mean(np.hypot(r[:, 0], r[:, 1]) * np.hypot(v[:, 0], v[:, 1]))
    return float(num / den) if den > 0 else 0.0


def section_samples(system, record, n_max: int) -> dict:
    """The record sampled at every Poincare section of the system: label -> (n_max, n_dofs),
    NaN-padded."""
    out = {}
    for label, (omega, phase) in section_clocks(system, record).items():
        _, xs, _ = poincare_section(record.t, record.q, record.v, omega, phase)
        arr = np.full((n_max, record.q.shape[1]), np.nan)
        k = min(len(xs), n_max)
        arr[:k] = xs[:k]
        out[label] = arr
    return out


class ProgressLines:
    """A ``progress`` callback for :func:`sweep_chunk` that prints one line per speed: the
    speed, its regime, how its steady state was reached, and the time elapsed and left."""

    def __init__(self, n_speeds: int, out=None):
        import sys

        self.n = n_speeds
        self.out = out or sys.stdout
        self.t0 = time.perf_counter()

    def __call__(self, i, rpm, regime, settling, seconds):
        elapsed = time.perf_counter() - self.t0
        left = elapsed / (i + 1) * (self.n - i - 1)
        how = {"settled": "settled", "steady_irregular": "steady, irregular",
               "chaotic_state": f"chaotic state (Lyapunov {settling.lyapunov_exponent:.0f} +- "
                                f"{settling.lyapunov_standard_error:.0f} 1/s)"}.get(settling.verdict, "NOT settled (cap)")
        print(f"[{i + 1}/{self.n}] {rpm:8.1f} rpm: {regime}, {how} after {settling.transient_revolutions:.0f} "
              f"revolutions, {seconds:.1f} s; elapsed {elapsed:.0f} s, about {left:.0f} s left",
              file=self.out, flush=True)


def largest_lyapunov(system, state, revolutions: int, d0: float = 1e-9) -> float:
    """Largest Lyapunov exponent (1/s) of the model at this speed, from two nearby trajectories
    (:func:`rotorstudy.analysis.regimes.lyapunov_flow` on the integrator's state).

    The second trajectory starts ``d0`` (m, in the displacement-velocity norm with velocities
    scaled by the reference spool's period) away in a random direction and is renormalised to
    ``d0`` after every revolution of the reference spool; the time (and with it every spool
    angle) is carried as an unperturbed component. ``state`` should be on the attractor (after a
    transient); it is left as it is. The Newton tolerance is tightened to ``d0 / 1e4`` for the
    run: otherwise the solver's own convergence error, different on the two trajectories, would
    grow the separation by itself.
    """
    n = system.n
    period = system.steps_per_revolution * system.dt
    t0, angles0 = state.t, np.asarray(state.angles, float).copy()

    def one_revolution(x, _period):
        t = x[-1]
        st = State(t, x[:n].copy(), x[n:2 * n].copy(), x[2 * n:3 * n].copy(), angles0 + system.omegas * (t - t0))
        advance(system, st, system.steps_per_revolution, newton_tol=d0 * 1e-4)
        return np.concatenate([st.q, st.v, st.a, [st.t]])

    # displacement, velocity x period / 2 pi; the integrator's accelerations and the time are carried
    weights = np.concatenate([np.ones(n), np.full(n, period / (2 * np.pi)), np.zeros(n + 1)])
    return lyapunov_flow(one_revolution, np.concatenate([state.q, state.v, state.a, [state.t]]), period,
                         revolutions, d0=d0, weights=weights)


def operating_point(case, rpm: float, name: str = "case", extra_attrs: dict | None = None, progress=None):
    """One operating point run to its steady state, as a dataset: the one path that the CLI
    (``rotorstudy run``) and the workflow's single-speed scripts (VC, SFD cases) share.

    Parameters
    ----------
    case : Case or dict
        A validated case, or a case mapping (validated here).
    rpm : float
        Reference spool speed, rpm.
    name : str
        The name of a case given as a mapping (in the messages and the dataset).
    extra_attrs : dict, optional
        Added to the dataset's provenance attributes.
    progress : callable, optional
        Passed to :func:`rotorstudy.solver.run_operating_point`.

    Returns
    -------
    (xarray.Dataset, System, Record)
    """
    if isinstance(case, dict):
        case = case_from_dict(case, name)
    system = build_system(case, float(rpm))
    record, _ = run_operating_point(system, progress=progress)
    ds = operating_point_dataset(system, record)
    ds.attrs.update(extra_attrs or {})
    return ds, system, record


class DecayTimes:
    """The decay time of each speed of a run (:func:`~rotorstudy.solver.linearised.decay_time`)
    from the links linearised at the static equilibrium once: the equilibrium and the links'
    tangent there do not depend on the speed, except for linear bearings, whose coefficients
    follow it (then again at every speed). Linearising costs about 50 ms (its average over 4096
    cage angles), four times the eigenvalues; a run-up of the SFD study did it at every speed."""

    def __init__(self):
        self.links = None

    def __call__(self, system) -> float:
        from ..solver.linearised import decay_time, linearised_links

        if self.links is None or system.engine.linear_bearings:
            self.links = linearised_links(system)
        return decay_time(system, self.links)


def run_ups(case, paths: dict, name: str = "case") -> dict:
    """Run-ups along several speed paths (reference rpm; ``paths[key]`` a list whose last speed
    is the operating point), each from the static equilibrium at its first speed and settled at
    every speed with every forcing phase continuous (:func:`run_up_operating_point`). Paths
    that begin with the same speeds run them once and part where they differ: each one's
    states are the ones it would reach alone (a continued speed starts from a copy,
    :func:`~rotorstudy.solver.restart_state`). Returns ``{key: (system, record)}`` at each
    path's last speed."""
    if isinstance(case, dict):
        case = case_from_dict(case, name)
    engine = load_engine(case.engine_path, overrides=case.engine_overrides())
    out = {}
    decay = DecayTimes()

    def follow(keys, depth, system, state, record):
        for k in keys:
            if len(paths[k]) == depth:
                out[k] = (system, record)
        ahead = {}
        for k in keys:
            if len(paths[k]) > depth:
                ahead.setdefault(float(paths[k][depth]), []).append(k)
        for rpm, group in ahead.items():
            at = build_system(case, rpm, engine=engine, like=system)
            rec, end = run_operating_point(at, start_state(at) if state is None else restart_state(at, state),
                                           decay_time=decay(at))
            follow(group, depth + 1, at, end, rec)

    follow([k for k in paths if len(paths[k])], 0, None, None, None)
    return out


def run_up_operating_point(case, rpm: float, ramp_rpms, name: str = "case", extra_attrs: dict | None = None):
    """The operating point at ``rpm`` reached as a run-up reaches it: from the static equilibrium
    at ``ramp_rpms[0]``, settled at every speed of ``ramp_rpms`` and then at ``rpm``, with every
    forcing phase continuous (the branch a run-up follows where responses coexist; compare
    :func:`operating_point`, which starts at ``rpm`` from the static equilibrium).

    Returns ``(dataset, system, record)`` as :func:`operating_point` does; the dataset's
    ``start`` attribute says how the speed was reached.
    """
    (system, record), = run_ups(case, {"up": list(ramp_rpms) + [float(rpm)]}, name).values()
    return run_up_dataset(system, record, rpm, ramp_rpms, extra_attrs), system, record


def run_up_dataset(system, record, rpm: float, ramp_rpms, extra_attrs: dict | None = None) -> xr.Dataset:
    """The dataset of an operating point reached by a run-up through ``ramp_rpms``
    (:func:`run_ups`), its ``start`` attribute saying how."""
    ds = operating_point_dataset(system, record)
    ramp = list(ramp_rpms)
    ds.attrs["start"] = (f"run-up: static equilibrium at {ramp[0]:g} rpm, then {len(ramp) - 1} more speeds up to "
                         f"{rpm:g} rpm, each settled, phases continuous" if ramp else "static equilibrium")
    ds.attrs.update(extra_attrs or {})
    return ds


class _ChunkResults:
    """What a chunk keeps of each speed, filled speed by speed (NaN, or the diverged code, where
    a speed diverged); the per-case layout (sections, spectral orders, the classifier's section)
    is fixed at the first speed, the same for every speed of the case."""

    def __init__(self, n_speeds: int, nodes: list):
        n, m = n_speeds, len(nodes)
        self.n_nodes = m
        self.values = {
            "peak_to_peak": np.full((n, m, 2), np.nan),
            "mean": np.full((n, m, 2), np.nan),
            "poincare_period": np.zeros((n, m), dtype=np.int32),
            "poincare_spread": np.full((n, m), np.nan),
            "incommensurate_peaks": np.zeros((n, m), dtype=np.int32),
            "zero_one_K": np.full((n, m), np.nan),
            "regime_code": np.full((n, m), REGIMES.index("diverged"), dtype=np.int32),
            "whirl_direction": np.full((n, m), np.nan),
            "newton_per_step": np.full(n, np.nan),
            "sfd_eps_peak": np.full(n, np.nan),
            "diverged": np.zeros(n, dtype=bool),
            **{k: np.full(n, np.nan) for k in SETTLING_VARIABLES},
            **{k: np.zeros(n, dtype=np.int64) for k in WORK_COUNTS},
            LEAST_STEPS: np.full(n, -1, dtype=np.int64),
            "local_error_estimate": np.full(n, np.nan),
            "coordinate_residual": np.full((n, m, 2), np.nan),
            "coordinate_statistics_residual": np.full((n, m, 2), np.nan),
            "start_time": np.full(n, np.nan),
            "start_max_transient_revolutions": np.full(n, np.nan),
        }
        self.sections = None  # label -> (speed, sample, node, direction)
        self.spectrum_orders = None
        self.messages = []

    def lay_out(self, system, n_speeds: int) -> None:
        """The case's record layout, from its first system: the classifier's section, the
        forcing period, the spectral orders (the record is whole revolutions: its bins are
        ``k / record_revs`` orders) and the Poincare sections' sizes."""
        self.label, self.stride = classifier_section(system)
        self.t_f = forcing_period_revolutions(system)
        _, record_revs = record_lengths(system)
        self.spectrum_orders = np.arange(int(SPECTRUM_MAX_ORDER * record_revs + 1e-9) + 1) / record_revs
        self.values["spectrum"] = np.full((n_speeds, len(self.spectrum_orders), self.n_nodes), np.nan)
        for key in ("start_q", "start_v", "start_a"):  # each speed's start, to rerun it alone (study.convergence)
            self.values[key] = np.full((n_speeds, system.n), np.nan)
        self.values["start_angles"] = np.full((n_speeds, len(system.omegas)), np.nan)
        self.sections = {lab: np.full((n_speeds, int(record_revs * order + 1e-9) + 1, self.n_nodes, 2), np.nan)
                         for lab, (sp, order) in system.sections().items()
                         for order in [order * system.omegas[sp] / system.reference_omega]}

    def keep_start(self, i: int, state, cap) -> None:
        """Speed ``i``'s start state and its transient cap (NaN: the case's), before the run moves it."""
        v = self.values
        v["start_q"][i], v["start_v"][i], v["start_a"][i] = state.q, state.v, state.a
        v["start_angles"][i] = state.angles
        v["start_time"][i] = state.t
        v["start_max_transient_revolutions"][i] = float("nan") if cap is None else float(cap)

    def store(self, i: int, system, rec, settings: dict, n_max_period: int) -> int:
        """Keep speed ``i``'s record: amplitudes, work, the steady-state test, sections, spectra,
        whirl and regime indicators per node; returns the first node's regime code."""
        v, m = self.values, self.n_nodes
        q = rec.q.reshape(len(rec.t), m, 2)
        v["peak_to_peak"][i] = peak_to_peak(q)
        v["local_error_estimate"][i] = local_error_share(system, rec.q, v["peak_to_peak"][i])
        v["mean"][i] = q.mean(axis=0)
        v["newton_per_step"][i] = rec.newton_per_step
        v["sfd_eps_peak"][i] = rec.eps_peak
        for k in WORK_COUNTS:
            v[k][i] = rec.work.get(k, 0)
        st = rec.settling
        v["verdict"][i] = VERDICTS.index(st.verdict)
        v[LEAST_STEPS][i] = st.least_steps
        if st.coordinate_residuals is not None:  # what decided the verdict, per coordinate
            v["coordinate_residual"][i] = st.coordinate_residuals[0].reshape(m, 2)
            v["coordinate_statistics_residual"][i] = st.coordinate_residuals[1].reshape(m, 2)
        v["time_step"][i] = st.time_step
        for key, attr in (("settled", "settled"), ("transient_revolutions", "transient_revolutions"),
                          ("settle_residual", "residual"), ("settle_statistics_residual", "statistics_residual"),
                          ("decay_time", "decay_time"), ("lag_revolutions", "lag_revolutions"),
                          ("lyapunov_exponent", "lyapunov_exponent"),
                          ("lyapunov_standard_error", "lyapunov_standard_error")):
            v[key][i] = float(getattr(st, attr))
        for lab, arr in section_samples(system, rec, max(a.shape[1] for a in self.sections.values())).items():
            k = self.sections[lab].shape[1]
            self.sections[lab][i] = arr[:k].reshape(k, m, 2)
        f0 = system.reference_omega / (2 * np.pi) / (self.t_f if np.isfinite(self.t_f) else 1.0)
        vq = rec.v.reshape(len(rec.t), m, 2)
        _, amp = order_spectrum(rec.t, q[:, :, 1], system.reference_omega / (2 * np.pi))
        k = min(len(amp), v["spectrum"].shape[1])
        v["spectrum"][i, :k] = amp[:k]
        for j in range(m):
            v["whirl_direction"][i, j] = whirl_direction(q[:, j, :], vq[:, j, :])
            sec = self.sections[self.label][i, :, j, :] if self.label else None
            ind = regime_indicators(rec.t, q[:, j, :], sec, self.stride, f0, system.steps_per_revolution, settings,
                                    n_max_period)
            for key, val in ind.items():
                v[key][i, j] = val
        v["verdict"][i] = VERDICTS.index(refined_verdict(st.verdict, [REGIMES[int(c)] for c in v["regime_code"][i]]))
        return int(v["regime_code"][i, 0])


def local_error_share(system, q: np.ndarray, pp: np.ndarray) -> float:
    """The record's largest local error estimate of a step (the scheme's
    :meth:`~rotorstudy.solver.schemes.TimeScheme.local_error`), relative to its node's
    peak-to-peak (the larger of its x and y; ``pp`` nodes x 2): how far one step's displacement
    is from the exact one, in shares of the motion."""
    if len(q) < 4:
        return float("nan")
    est = time_scheme(system.case.integration).local_error(q).max(axis=0).reshape(pp.shape)
    return float((est / np.maximum(pp.max(axis=1, keepdims=True), 1e-300)).max())


def _speed_start(system, state, start, first: bool, first_max_transient: float, name: str):
    """Where a speed of a chunk starts and its transient cap: the previous speed's final state
    (phases continuous, the case's cap); at the chunk's first speed the chained ``start``, else
    the static equilibrium with the cap ``first_max_transient``."""
    if state is None and first and start is not None:
        if start.q.shape != (system.n,):
            raise ValueError(f"{name}: the chunk's start state has {start.q.size} coordinates, the case's "
                             f"model {system.n}: it comes from another case")
        return restart_state(system, start), None
    if state is None:
        return start_state(system), first_max_transient
    return restart_state(system, state), None


def sweep_chunk(case_doc: dict, rpms, first_max_transient: float, name: str,
                classification: dict | None = None, progress=None, start=None) -> xr.Dataset:
    """Run a chunk of speeds with continuation; return its sweep dataset (:func:`sweep_dataset`).

    Each speed continues from the previous speed's final state with every
    forcing phase continuous. The first starts from ``start`` (the final
    state of the chunk before it in the same direction, :func:`final_state`),
    so that chunks chained this way follow one branch as one run-up does; or,
    without ``start``, from the static equilibrium, with the transient cap
    ``first_max_transient`` revolutions instead of the case's (then a first
    speed inside a band of coexisting responses lands on whichever branch the
    static start reaches). Each speed integrates until the motion has settled
    (:func:`rotorstudy.solver.run_operating_point`), and keeps the Poincare
    sections (once per revolution of each spool, per common period, per
    forcing period), the peak-to-peak amplitude, the regime indicators and how
    the steady state was reached. A speed that diverges is marked and logged, and
    the next one starts afresh from the static equilibrium.
    """
    case = case_from_dict(dict(case_doc, name=name), name)
    engine = load_engine(case.engine_path, overrides=case.engine_overrides())
    settings = dict(REGIME_DEFAULTS, **(classification or {}))
    n_max_period = int(case.integration.record_forcing_periods) - 1
    results = _ChunkResults(len(rpms), list(case.record_nodes))
    state = system = None
    decay = DecayTimes()
    for i, rpm in enumerate(rpms):
        t_speed = time.perf_counter()
        system = build_system(case, float(rpm), engine=engine, like=system)
        if results.sections is None:
            results.lay_out(system, len(rpms))
            print(f"{name}: {system.time_step_note()} at {rpm:g} rpm", flush=True)
        tau = decay(system)
        state, cap = _speed_start(system, state, start, i == 0, first_max_transient, name)
        results.keep_start(i, state, cap)
        try:
            rec, state = run_operating_point(system, state, max_transient_revolutions=cap, decay_time=tau)
        except SimulationError as exc:
            results.values["diverged"][i] = True
            results.messages.append(str(exc))
            print(f"warning: {exc}; speed marked as diverged, next speed restarts from static equilibrium",
                  flush=True)
            state = None
            continue
        regime = results.store(i, system, rec, settings, n_max_period)
        if progress is not None:
            progress(i, rpm, REGIMES[regime], rec.settling, time.perf_counter() - t_speed)
    return sweep_dataset(case, engine, system, rpms, results, state, dict(
        study=name, settings=settings, n_max_period=n_max_period, first_max_transient=first_max_transient,
        chained=start is not None))


def sweep_dataset(case, engine, system, rpms, results: _ChunkResults, state, meta: dict) -> xr.Dataset:
    """The chunk's dataset: every variable as :data:`rotorstudy.io.SWEEP_VARIABLES` declares it,
    the final state (for the next chunk) and the provenance."""
    ds = xr.Dataset(coords={
        "rpm": ("rpm", np.asarray(rpms, float), {"units": "rpm",
                                                 "long_name": f"{reference_spool(engine)} (reference spool) speed"}),
        "node": ("node", np.array(list(case.record_nodes))),
        "direction": ("direction", np.array(["x", "y"])),
    })
    if results.spectrum_orders is not None:
        ds = ds.assign_coords(order=("order", results.spectrum_orders, {
            "units": "1", "long_name": "frequency in orders of the reference spool's speed"}))
    for lab, arr in (results.sections or {}).items():
        ds[f"poincare_{lab}"] = sweep_variable(f"poincare_{lab}", arr)
    values = dict(results.values)
    values["settled"] = np.where(np.isfinite(values["settled"]), values["settled"], 0).astype(np.int8)
    # a diverged speed has no verdict: unsettled
    values["verdict"] = np.where(np.isfinite(values["verdict"]), values["verdict"],
                                 VERDICTS.index("unsettled")).astype(np.int8)
    for key in SWEEP_VARIABLES:
        if key in values:
            ds[key] = sweep_variable(key, values[key], n_max=meta["n_max_period"])
    if state is not None:  # for the next chunk of the same direction (final_state)
        for key, val in (("final_q", state.q), ("final_v", state.v), ("final_a", state.a),
                         ("final_angles", np.asarray(state.angles, float))):
            ds[key] = sweep_variable(key, val)
        ds.attrs["final_time"] = float(state.t)
        ds.attrs["final_rpm"] = float(rpms[-1])
    for s in engine.spools:
        per_rpm = spool_speeds(engine, 1.0, case.speed_ratio)[s] / RPM
        ds["rpm_" + s] = sweep_variable("rpm_" + s, np.asarray(rpms, float) * per_rpm)
    ds.attrs["classification"] = json.dumps(meta["settings"], sort_keys=True)
    ds.attrs.update(case_provenance(case, engine, _sweep_provenance(case, system, results, meta)))
    return ds


def _sweep_provenance(case, system, results: _ChunkResults, meta: dict) -> dict:
    common = system.spool_period() if system is not None else None
    return {
        "study": meta["study"],
        "speed_ratio": float(case.speed_ratio) if case.speed_ratio is not None else float("nan"),
        "common_period_revolutions": float("nan") if common is None else float(common),
        "forcing_period_revolutions": float(results.t_f) if system is not None else float("nan"),
        "forcing_orders": json.dumps({k: float(v) for k, v in system.forcing_orders().items()}) if system else "{}",
        "classifier_section": str(results.label) if system is not None else "",
        "classifier_samples_per_forcing_period": int(results.stride) if system is not None else 0,
        "first_max_transient_revolutions": float(meta["first_max_transient"]),
        "steps_per_revolution_requested": int(case.integration.steps_per_revolution),
        "first_speed_start": ("continued from the final state of the chunk before (a run-up or run-down through "
                              "the chunk boundary)") if meta["chained"] else "static equilibrium under gravity",
        "divergence_messages": "\n".join(results.messages),
        "units": "SI; rpm for speeds",
    }


def final_state(chunk: xr.Dataset) -> State | None:
    """The state a chunk ended in (:func:`sweep_chunk`), to start the next chunk of its
    direction from; None if it has none (every speed diverged)."""
    if "final_q" not in chunk:
        return None
    return State(float(chunk.attrs["final_time"]), chunk["final_q"].values.copy(), chunk["final_v"].values.copy(),
                 chunk["final_a"].values.copy(), chunk["final_angles"].values.copy())
