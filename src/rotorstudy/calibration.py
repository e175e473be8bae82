"""Calibration of the reconstructed engine values to the paper's linear results.

The engine file's ``calibration`` block names factors, each multiplying some
reconstructed values (diameters of chosen shaft elements, spring
stiffnesses), and two kinds of target:

``targets_hz``
    natural frequencies of the linear model of Section 3 (bearings as linear
    links, standstill, no damping): Table 3;
``critical_speeds``
    the first critical speed of an observed node, as the paper reads it from
    its bifurcation diagrams (Sec 4.1.3): the speed of the first resonance
    peak of the node's peak-to-peak ``y`` response in a given configuration.
    It is evaluated cheaply on the engine linearised at its static
    equilibrium (:mod:`rotorstudy.solver.linearised`: bearing contact
    stiffness averaged over the cage, SFD pi-film damping), driven by the
    case's unbalances over a speed grid; the nonlinear sweeps of the study
    check it (``results/tables/critical_speeds.csv``).

Two steps, because the two kinds of target behave differently:

1. The reconstruction itself (the element sizes, node positions, strut and
   mount values written in the engine file) comes from a derivative-free
   search over those values within the bounds of a buildable engine, scored
   on all targets (each error over its tolerance). A first critical speed
   jumps from one resonance peak to another as the peaks' heights cross the
   half-of-the-largest rule, so only such a search can follow it.
2. :func:`calibrate` then fits the file's factors by least squares on their
   logarithms to the frequencies, which are smooth, with a pull towards 1
   (``regularisation`` times the log-factors: at 0.4, doubling a factor costs
   as much as a 0.28 % error in a frequency, so the reconstruction changes no
   more than it must) and the physical
   requirements of :func:`rotorstudy.engine.model.physical_margins` (shafts
   fit their bearings and each other) as penalties that vanish where they are
   met: a calibrated engine can be built. It evaluates and reports the
   critical speeds of the result.

:func:`write_factors` puts the result back into the YAML text.
"""
from __future__ import annotations

import copy
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from .engine.assembly import assemble
from .engine.modal import undamped_frequencies
from .engine.model import EngineError, build_engine, physical_margins
from .yamlio import load_yaml

#: grid step of the linearised response that locates a critical speed, rpm of the reference spool
CRITICAL_GRID_RPM = 100.0


def distinct_frequencies(freqs: np.ndarray, rtol: float = 1e-6) -> np.ndarray:
    """Drop repeated eigenvalues (the x/y pairs of an isotropic, non-spinning model)."""
    out: list[float] = []
    for f in np.sort(freqs):
        if not out or abs(f - out[-1]) > rtol * max(f, 1.0):
            out.append(float(f))
    return np.array(out)


def linear_frequencies(engine, n: int) -> np.ndarray:
    """Lowest ``n`` distinct undamped frequencies (Hz) of the engine's linear model
    (bearings as their ``linear_stiffness``, standstill)."""
    return distinct_frequencies(undamped_frequencies(assemble(engine, bearings_linear=True)))[:n]


@dataclass
class CriticalTarget:
    node: int
    spool: str
    spool_rpm: float
    source: str


def critical_targets(cal: dict) -> tuple:
    """``(targets, case, rpm_range)`` of the ``critical_speeds`` block (empty if there is none)."""
    block = cal.get("critical_speeds")
    if not block:
        return [], {}, None
    targets = [CriticalTarget(int(t["node"]), str(t["spool"]), float(t["rpm"]), str(t.get("source", "")))
               for t in block["targets"]]
    return targets, dict(block.get("case", {})), tuple(float(r) for r in block["rpm_range"])


def critical_speed_system(engine, case_keys: dict, filename: str):
    """The linearised-response system of the ``critical_speeds`` case at a nominal speed."""
    from .solver import build_system, case_from_dict

    case = case_from_dict(dict(case_keys, engine=str(filename), name="critical speeds"), f"{filename} calibration")
    return build_system(case, 10000.0, engine=engine)


def critical_speeds(engine, targets: list, case_keys: dict, rpm_range, filename: str) -> np.ndarray:
    """Each target node's first critical speed (rpm of the target's spool) in the linearised engine.

    The first local maximum of the node's linearised peak-to-peak ``y``
    response at its own spool's order (that spool's unbalances alone) that
    reaches half the largest over ``rpm_range`` (reference
    spool), on a ``CRITICAL_GRID_RPM`` grid refined by a parabola
    (:func:`rotorstudy.solver.linearised.first_peak`).
    """
    from .engine.kinematics import RPM, spool_speeds
    from .solver.linearised import first_peak, linearised_links, unbalance_response

    system = critical_speed_system(engine, case_keys, filename)
    rpms = np.arange(rpm_range[0], rpm_range[1] + 0.5 * CRITICAL_GRID_RPM, CRITICAL_GRID_RPM)
    per_rpm = {s: w / RPM for s, w in spool_speeds(engine, 1.0, system.case.speed_ratio).items()}
    lin = linearised_links(system)
    pp = [unbalance_response(system, rpms, [t.node], lin, spool=t.spool)[:, 0] for t in targets]
    return np.array([first_peak(rpms, pp[j]) * per_rpm[t.spool] for j, t in enumerate(targets)])


@dataclass
class CalibrationResult:
    factors: dict
    frequencies_hz: np.ndarray
    targets_hz: np.ndarray
    critical_rpm: np.ndarray
    critical_targets: list
    margins: list  # physical requirements of the calibrated engine (engine.model.Margin)

    @property
    def errors_percent(self) -> np.ndarray:
        """Frequency errors, then critical-speed errors, in percent."""
        crit = np.array([t.spool_rpm for t in self.critical_targets])
        return np.concatenate([100.0 * (self.frequencies_hz / self.targets_hz - 1.0),
                               100.0 * (self.critical_rpm / crit - 1.0) if len(crit) else []])


def _with_factors(doc: dict, names: list, values) -> dict:
    d = copy.deepcopy(doc)
    for k, v in zip(names, values):
        d["calibration"]["factors"][k]["value"] = float(v)
    return d


def evaluate(doc: dict, filename: str) -> tuple:
    """Frequencies (Hz), critical speeds (spool rpm) and physical margins of an engine document."""
    cal = doc["calibration"]
    engine = build_engine(doc, filename, check_physical=False)
    freqs = linear_frequencies(engine, len(cal.get("targets_hz", [])))
    targets, case_keys, rpm_range = critical_targets(cal)
    crit = critical_speeds(engine, targets, case_keys, rpm_range, filename) if targets else np.zeros(0)
    margins = physical_margins(engine.components, engine.bearings,
                               {c["name"]: i for i, c in enumerate(doc["components"])})
    return freqs, crit, margins


def calibrate(path, regularisation: float = 0.4, start: str = "file") -> CalibrationResult:
    """Fit the calibration factors of an engine file to its targets (see the module docstring).

    Parameters
    ----------
    start : {"file", "one"}
        Start from the file's factor values or from 1 (the bare reconstruction).
    """
    path = Path(path)
    doc = load_yaml(path.read_bytes())
    cal = doc.get("calibration")
    if not cal or not cal.get("targets_hz"):
        raise EngineError(f"{path}: calibration.targets_hz: missing; nothing to calibrate against")
    freq_targets = np.asarray(cal.get("targets_hz", []), float)
    crit_targets, _, _ = critical_targets(cal)
    tol_f = float(cal.get("tolerances", {}).get("frequency", 0.01))
    names = list(cal["factors"])
    lo = np.log([cal["factors"][k].get("bounds", [1e-3, 1e3])[0] for k in names])
    hi = np.log([cal["factors"][k].get("bounds", [1e-3, 1e3])[1] for k in names])
    first = [cal["factors"][k]["value"] if start == "file" else 1.0 for k in names]
    x0 = np.clip(np.log(first), lo + 1e-9, hi - 1e-9)

    def residual(x):
        d = _with_factors(doc, names, np.exp(x))
        engine = build_engine(d, str(path), check_physical=False)
        f = linear_frequencies(engine, len(freq_targets))
        margins = physical_margins(engine.components, engine.bearings,
                                   {c["name"]: i for i, c in enumerate(d["components"])})
        short = np.array([max(0.0, -m.margin) for m in margins]) / 1e-3  # mm short
        return np.concatenate([(f / freq_targets - 1.0) / tol_f, 10.0 * short, regularisation * x])

    sol = least_squares(residual, x0, bounds=(lo, hi), x_scale=1.0, diff_step=1e-6, xtol=1e-12, ftol=1e-12,
                        max_nfev=400)
    factors = {k: float(v) for k, v in zip(names, np.exp(sol.x))}
    f, c, margins = evaluate(_with_factors(doc, names, np.exp(sol.x)), str(path))
    return CalibrationResult(factors=factors, frequencies_hz=f, targets_hz=freq_targets, critical_rpm=c,
                             critical_targets=crit_targets, margins=margins)


def write_factors(path, factors: dict) -> None:
    """Replace the ``value`` of each calibration factor in the YAML file, keeping its layout."""
    path = Path(path)
    text = path.read_text()
    start = text.find("\ncalibration:")
    if start < 0:
        raise EngineError(f"{path}: calibration: no calibration block to write into")
    head, block = text[:start], text[start:]
    for name, value in factors.items():
        pattern = re.compile(rf"(^\s+{re.escape(name)}:\s*\{{\s*value:\s*)([^,}}]+)", re.M)
        block, count = pattern.subn(lambda m: f"{m.group(1)}{value:.6g}", block)
        if count != 1:
            raise EngineError(f"{path}: calibration.factors.{name}: expected one '{{value: ...}}' line, found {count}")
    path.write_text(head + block)


def sweep_first_peak(ds, node: int, spool: str) -> tuple:
    """First resonance peak (rpm of ``spool``) of a node's response at its own spool's order in
    a gathered sweep (run-up branch), by the same rule as the linearised estimate: ``(rpm,
    fold)``, ``fold`` true where the run-up drops off the resonance right after the peak (a
    hardening branch's fold; the peak is then the last speed before the drop)."""
    from .io import spool_speed_per_rpm
    from .solver.linearised import first_peak
    from .analysis.resonance import JUMP_FRACTION
    from .io import order_amplitude

    sel = ds.isel(branch=0)
    speeds = sel[f"rpm_{spool}"].values
    amp = order_amplitude(sel, node, spool_speed_per_rpm(ds, spool))
    ok = np.isfinite(amp)
    speeds, amp = speeds[ok], amp[ok]
    peak = first_peak(speeds, amp)
    i = int(np.argmin(np.abs(speeds - peak)))
    i = i if amp[i] >= amp[max(i - 1, 0)] else i - 1
    fold = bool(i + 1 < len(amp) and amp[i + 1] < (1.0 - JUMP_FRACTION) * amp[i])
    return (float(speeds[i]) if fold else float(peak)), fold


def critical_speed_rows(engine_path, sweeps: dict) -> list:
    """The first critical speeds: the paper's, the calibration's linearised estimate, and the
    nonlinear sweep's (``sweeps``: figure -> (gathered dataset, figure spec)), rpm of each spool."""
    doc = load_yaml(Path(engine_path).read_bytes())
    cal = doc.get("calibration", {})
    targets, case_keys, rpm_range = critical_targets(cal)
    engine = build_engine(doc, str(engine_path))
    linear = critical_speeds(engine, targets, case_keys, rpm_range, str(engine_path)) if targets else []
    rows = []
    for t, lin in zip(targets, linear):
        row = dict(node=t.node, spool=t.spool, paper_rpm=t.spool_rpm, linearised_rpm=round(float(lin), 1),
                   linearised_error_percent=round(100 * (lin / t.spool_rpm - 1), 2), source=t.source)
        for fig, (ds, spec) in sweeps.items():
            if spec["node"] == t.node and spec["spool"] == t.spool:
                nl, fold = sweep_first_peak(ds, t.node, t.spool)
                row.update(sweep_figure=fig, sweep_rpm=round(nl, 1), sweep_error_percent=round(100 * (nl / t.spool_rpm - 1), 2),
                           sweep_fold=fold,
                           linearised_vs_sweep_percent=round(100 * (lin / nl - 1), 2))
        rows.append(row)
    return rows
