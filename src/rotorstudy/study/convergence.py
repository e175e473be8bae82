"""Step convergence as a product output: a sample of a study's speeds rerun with a finer step
from the very state each started from in the study, and what changes.

A sweep keeps every speed's start (``start_q``, ``start_v``, ``start_a``, ``start_angles``,
``start_time`` and its transient cap, :mod:`.sweep`); :func:`rerun_speed` runs that speed alone from
it with ``factor`` times the steps per revolution (and ``max_time_step`` divided by it), through
the sweep's own code (:func:`~.sweep.sweep_chunk` with that start), so the finer run is measured
and classified exactly as the study's; :func:`convergence_rows` sets the two side by side per
recorded node: the regime class, the verdict, the peak-to-peak and whether they agree.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..analysis.regimes import REGIMES, VERDICTS
from ..solver.case import IntegrationOptions
from ..solver.state import State
from .sweep import sweep_chunk


@dataclass(frozen=True)
class ConvergenceOptions:
    """The config's ``convergence`` block, checked once: every ``every``-th speed of each study's
    first branch (from its first) is rerun with ``factor`` times the steps per revolution."""

    every: int = 8
    factor: int = 4

    def __post_init__(self):
        for name, low in (("every", 1), ("factor", 2)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise ValueError(f"convergence.{name}: {value!r}; allowed: a whole number of at least {low}")

    @classmethod
    def from_mapping(cls, mapping: dict | None) -> "ConvergenceOptions":
        return cls(**(mapping or {}))


def sample_speeds(ds: xr.Dataset, options: ConvergenceOptions) -> list:
    """The speeds (rpm) of the sample: every ``every``-th of the first branch, diverged ones left out."""
    first = ds.isel(branch=0)
    ok = ~first["diverged"].values.astype(bool)
    return [float(r) for k, r in enumerate(first["rpm"].values) if k % options.every == 0 and ok[k]]


def finer_case(case_doc: dict, factor: int) -> dict:
    """The case with ``factor`` times its steps per revolution and its ``max_time_step`` over it."""
    integration = dict(case_doc.get("integration") or {})
    defaults = IntegrationOptions.from_mapping(integration)
    integration["steps_per_revolution"] = int(defaults.steps_per_revolution) * int(factor)
    integration["max_time_step"] = float(defaults.max_time_step) / int(factor)
    return dict(case_doc, integration=integration)


def rerun_speed(case_doc: dict, ds: xr.Dataset, rpm: float, factor: int, name: str,
                classification: dict | None = None) -> xr.Dataset:
    """The sweep's speed ``rpm`` (first branch) run alone with the finer step from the state it
    started from in ``ds``, with its transient cap: a one-speed sweep dataset."""
    first = ds.isel(branch=0).sel(rpm=rpm)
    if "start_q" not in first or not np.isfinite(first["start_q"].values).all():
        raise ValueError(f"{name}: the sweep has no start state at {rpm:g} rpm (a dataset written before "
                         "the starts were kept, or a speed that diverged)")
    start = State(float(first["start_time"]), first["start_q"].values.copy(), first["start_v"].values.copy(),
                  first["start_a"].values.copy(), first["start_angles"].values.copy())
    cap = float(first["start_max_transient_revolutions"])
    case = finer_case(case_doc, factor)
    if np.isfinite(cap):  # the study's first speed of a chunk from the static equilibrium: its own cap
        integration = dict(case["integration"], max_transient_revolutions=cap)
        case = dict(case, integration=integration)
    return sweep_chunk(case, [rpm], cap if np.isfinite(cap) else 0.0, name, classification=classification,
                       start=start)


CONVERGENCE_FIELDS = ["study", "rpm", "node", "class_coarse", "class_fine", "same_class", "verdict_coarse",
                      "verdict_fine", "same_verdict", "peak_to_peak_coarse_m", "peak_to_peak_fine_m",
                      "peak_to_peak_change", "local_error_coarse", "local_error_fine", "steps_coarse", "steps_fine"]


def _regime_class(label: str) -> str:
    return "periodic" if label.startswith("period-") else label


def convergence_rows(study: str, coarse: xr.Dataset, fine: xr.Dataset) -> list:
    """Per rerun speed and recorded node: the regime (and its class) and verdict at both steps,
    the peak-to-peak (the larger of x and y) at both and its relative change, the local error
    estimates and the steps per revolution used."""
    rows = []
    first = coarse.isel(branch=0)
    fine = fine.isel(branch=0) if "branch" in fine.dims else fine
    for rpm in fine["rpm"].values:
        c, f = first.sel(rpm=rpm), fine.sel(rpm=rpm)
        for node in fine["node"].values:
            lab_c, lab_f = (REGIMES[int(d["regime_code"].sel(node=node))] for d in (c, f))
            pp_c, pp_f = (float(d["peak_to_peak"].sel(node=node).max()) for d in (c, f))
            ver_c, ver_f = (VERDICTS[int(d["verdict"])] for d in (c, f))
            rows.append(dict(study=study, rpm=float(rpm), node=int(node), class_coarse=lab_c, class_fine=lab_f,
                             same_class=_regime_class(lab_c) == _regime_class(lab_f) and
                             (not lab_c.startswith("period-") or lab_c == lab_f),
                             verdict_coarse=ver_c, verdict_fine=ver_f, same_verdict=ver_c == ver_f,
                             peak_to_peak_coarse_m=pp_c, peak_to_peak_fine_m=pp_f,
                             peak_to_peak_change=(pp_f - pp_c) / pp_c if pp_c > 0 else float("nan"),
                             local_error_coarse=float(c["local_error_estimate"]) if "local_error_estimate" in c
                             else float("nan"),
                             local_error_fine=float(f["local_error_estimate"]),
                             steps_coarse=_steps(coarse), steps_fine=_steps(fine)))
    return rows


def _steps(ds: xr.Dataset) -> int:
    """The steps per revolution a sweep asked for (its provenance)."""
    return int(ds.attrs.get("steps_per_revolution_requested", 0))


def summary(rows: list) -> dict:
    """The shares of the rows (node x speed) whose class and verdict agree, and the largest
    peak-to-peak change where both are periodic and settled."""
    if not rows:
        return dict(rows=0, same_class=float("nan"), same_verdict=float("nan"), largest_periodic_change=float("nan"))
    both = [abs(r["peak_to_peak_change"]) for r in rows
            if r["same_class"] and r["class_coarse"].startswith("period-")
            and r["verdict_coarse"] == r["verdict_fine"] == "settled"]
    return dict(rows=len(rows), same_class=float(np.mean([r["same_class"] for r in rows])),
                same_verdict=float(np.mean([r["same_verdict"] for r in rows])),
                largest_periodic_change=float(max(both)) if both else float("nan"))


def changed_speeds(rows: list, study: str) -> list:
    """The speeds of ``study`` where a node's class or the verdict changed with the step."""
    return sorted({r["rpm"] for r in rows if r["study"] == study and not (r["same_class"] and r["same_verdict"])})


def convergence_markdown(rows: list, studies: list) -> str:
    """``step_convergence.md``: per study and overall, how much agrees under the finer step."""
    lines = ["# Step convergence: a sample of every study's speeds at a finer step, from the same start", "",
             "Each sampled speed is rerun from the state it started from in the study, with the steps per",
             "revolution multiplied (rotorstudy.study.convergence). A class is the regime's (periodic of the same",
             "period, quasi-periodic, chaotic); the verdict the steady-state test's. Peak-to-peak: the larger of x",
             "and y; its change where both runs settle periodic.", "",
             "| study | node-speeds | same class | same verdict | largest periodic change | speeds that changed |",
             "| --- | --- | --- | --- | --- | --- |"]
    for study in studies + ["all"]:
        sel = [r for r in rows if study == "all" or r["study"] == study]
        s = summary(sel)
        changed = "-" if study == "all" else ", ".join(f"{r:.0f}" for r in changed_speeds(rows, study)) or "none"
        pct = (lambda x: "-" if not np.isfinite(x) else f"{100 * x:.1f} %")
        lines.append(f"| {study} | {s['rows']} | {pct(s['same_class'])} | {pct(s['same_verdict'])} | "
                     f"{pct(s['largest_periodic_change'])} | {changed} |")
    return "\n".join(lines) + "\n"


def read_rows(path) -> list:
    """The rows of a ``step_convergence.csv`` with their numbers and flags typed back."""
    from ..io import read_csv

    rows = read_csv(path)
    for r in rows:
        for key in ("rpm", "peak_to_peak_coarse_m", "peak_to_peak_fine_m", "peak_to_peak_change", "local_error_coarse",
                    "local_error_fine"):
            r[key] = float(r[key])
        for key in ("node", "steps_coarse", "steps_fine"):
            r[key] = int(r[key])
        for key in ("same_class", "same_verdict"):
            r[key] = r[key] in ("True", "true", "1")
    return rows
