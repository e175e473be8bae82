"""The SFD study (Tables 6 and 7): where the engine without oil film peaks on a run-up, each
SFD variant reached by a run-up and from the static equilibrium, and the efficiency tables.

A leaf: no other module of the package imports it, so an edit reruns only the SFD rules.
"""
from __future__ import annotations

import json

import numpy as np
import xarray as xr

from ..analysis.resonance import resonance_peak
from ..engine.kinematics import RPM, spool_speeds
from ..engine.model import load_engine
from ..io import order_amplitude, read_dataset, without_final_state, write_csv
from ..solver import case_from_dict
from .sweep import operating_point, run_up_dataset, run_ups, sweep_chunk

def sfd_evaluation_rpm(target: dict, speed_ratio, engine_path, speed: str, resonance=None) -> tuple:
    """Reference-spool rpm at which an SFD target is evaluated, and a sentence saying where it comes from.

    ``speed`` is ``"paper"`` (the target's ``paper_rpm``, in rpm of its spool) or
    ``"resonance"`` (the ``resonance_reference_rpm`` of the :func:`sfd_resonance`
    dataset ``resonance``, a path or a dataset).
    """
    if speed == "resonance":
        ds = resonance if isinstance(resonance, xr.Dataset) else read_dataset(resonance)
        return (float(ds.attrs["resonance_reference_rpm"]),
                f"where node {target['node']} of the engine without oil film peaks, {target['spool']} "
                f"{ds.attrs['resonance_rpm']:.0f} rpm (run-up sweeps)")
    engine = load_engine(engine_path)
    per = spool_speeds(engine, 1.0, speed_ratio)[target["spool"]] / RPM
    return float(target["paper_rpm"]) / per, f"the paper's first critical speed, {target['spool']} {target['paper_rpm']:.0f} rpm"




def sfd_resonance(case_doc: dict, spool_rpm_range, step: float, node: int, spool: str, name: str,
                  refine: int = 4) -> xr.Dataset:
    """Find where ``node`` of the engine of ``case_doc`` (no oil film) peaks on a run-up, read on
    its own spool's order.

    A run-up sweep over ``spool_rpm_range`` (rpm of ``spool``) at ``step``; then a second run-up
    over the same speeds up to one coarse step below the coarse peak and on at ``step / refine``
    to one coarse step above it, so that it reaches the peak on the branch a run-up follows.
    The resonance is the largest amplitude at ``spool``'s order of the fine part, refined by a
    parabola, or, where the run-up drops off a hardening branch after it, that grid speed.
    The returned dataset holds the coarse sweep's speeds outside the refined part and the refined
    part (``rpm`` sorted and each speed once, as CF asks of a coordinate: where both sweeps ran a
    speed, the refined run's); its attrs give ``resonance_rpm`` (of ``spool``) and
    ``resonance_reference_rpm``.
    """
    case = case_from_dict(dict(case_doc, name=name), name)
    engine = load_engine(case.engine_path, overrides=case.engine_overrides())
    per = spool_speeds(engine, 1.0, case.speed_ratio)[spool] / RPM
    lo, hi = (float(r) for r in spool_rpm_range)
    cap = float(case.integration.max_transient_revolutions)
    coarse = np.arange(lo, hi + 0.5 * step, step)
    first = sweep_chunk(case_doc, coarse / per, cap, name)
    top = resonance_peak(coarse, order_amplitude(first, node, per))
    fine_part = np.arange(top - step, top + step + 1e-6, step / refine)
    path = np.concatenate([coarse[coarse < fine_part[0] - 1e-6], fine_part])
    second = sweep_chunk(case_doc, path / per, cap, name)
    fine = second.isel(rpm=slice(len(path) - len(fine_part), None))
    peak = resonance_peak(fine_part, order_amplitude(fine, node, per))
    outside = ~np.any(np.isclose(coarse[:, None], fine_part[None, :], rtol=0, atol=1e-6), axis=1)
    ds = xr.concat([first.isel(rpm=np.nonzero(outside)[0]), fine], dim="rpm", combine_attrs="override").sortby("rpm")
    ds = without_final_state(ds)
    ds["own_order_amplitude"] = ("rpm", order_amplitude(ds, node, per), {
        "units": "m", "long_name": f"y amplitude of node {node} at the order of {spool} (Hann spectrum)"})
    ds.attrs.update({"resonance_node": int(node), "resonance_spool": spool, "resonance_rpm": float(peak),
                     "resonance_reference_rpm": float(peak / per),
                     "resonance_method": f"run-up sweeps of the engine without oil film: {step:g} rpm of {spool}, "
                                         f"then a run-up on the same path refined to {step / refine:g} rpm around the "
                                         f"peak; the largest y amplitude of node {node} at the order of {spool} "
                                         "(parabola through it and its neighbours, or the last speed before a "
                                         "jump down)"})
    return ds


def sfd_run_up_rpms(target: dict, rpm: float, speed_ratio, engine_path, refine: int = 4) -> list:
    """The speeds (reference rpm) an SFD case runs up through before ``rpm``: from the bottom of
    the target's ``search_rpm`` (where the response is single-valued) in steps of
    ``search_step_rpm`` of its spool to one step below ``rpm``, then in steps of a ``refine``-th
    of that: the path of the resonance search's second run-up (:func:`sfd_resonance`), so that
    the no-oil case at the resonance is the search's own state and every variant follows the
    branch a run-up follows (a short run-up from the static equilibrium just below the resonance
    lands on the lower branch of a hardening one)."""
    engine = load_engine(engine_path)
    per = spool_speeds(engine, 1.0, speed_ratio)[target["spool"]] / RPM
    step = float(target["search_step_rpm"])
    top = float(rpm) * per
    coarse = np.arange(float(target["search_rpm"][0]), top - step + 1e-6, step)
    start = coarse[-1] if len(coarse) else top - step
    fine = start + step / refine * np.arange(1, int(np.ceil((top - start) / (step / refine) - 1e-9)))
    return [float(r / per) for r in np.concatenate([coarse, fine])]


def sfd_case(case, rpm: float, ramp_rpms, name: str, extra_attrs: dict | None = None) -> xr.Dataset:
    """One SFD variant at ``rpm`` on both branches a user can reach: the operating point after a
    run-up through ``ramp_rpms`` (:func:`run_up_operating_point`, the dataset itself) and the one
    started at ``rpm`` from the static equilibrium (``static_*`` variables and attributes). Where
    the two responses coexist they differ; elsewhere they are the same state."""
    return sfd_cases(case, {"at": (rpm, ramp_rpms, extra_attrs)}, name)["at"]


def sfd_cases(case, evaluations: dict, name: str) -> dict:
    """:func:`sfd_case` of one variant at several evaluation speeds, ``evaluations[key] = (rpm,
    ramp_rpms, extra_attrs)``: the run-ups share the speeds their paths begin with
    (:func:`run_ups`: the same states as run alone). Returns ``{key: dataset}``."""
    if isinstance(case, dict):
        case = case_from_dict(case, name)
    reached = run_ups(case, {k: list(ramp) + [float(rpm)] for k, (rpm, ramp, _) in evaluations.items()}, name)
    out = {}
    for key, (rpm, ramp, extra) in evaluations.items():
        system, record = reached[key]
        ds = run_up_dataset(system, record, rpm, ramp, extra)
        static, _, static_record = operating_point(case, rpm, name)
        ds["static_peak_to_peak"] = static["peak_to_peak"].assign_attrs(
            long_name="steady peak-to-peak displacement, started at this speed from the static equilibrium")
        ds["static_spectrum"] = (static["spectrum"].dims, static["spectrum"].values, dict(
            static["spectrum"].attrs, long_name="amplitude spectrum, started at this speed from the static equilibrium"))
        ds.attrs["static_settling_verdict"] = static_record.settling.verdict
        out[key] = ds
    return out


#: the starts an SFD case is evaluated from: the run-up (the tables' first columns) and the static
#: equilibrium at the evaluation speed
SFD_STARTS = ("run_up", "static")


def vibration_amplitude(ds: xr.Dataset, node: int, start: str = "run_up") -> float:
    """The amplitude the SFD efficiency is measured on: steady peak-to-peak y displacement, m,
    on the run-up branch or from the static start (:func:`sfd_case`)."""
    var = "peak_to_peak" if start == "run_up" else "static_peak_to_peak"
    return float(ds[var].sel(node=node, direction="y"))


def own_order_amplitude(ds: xr.Dataset, node: int, spool: str, start: str = "run_up") -> float:
    """The y amplitude of ``node`` at the order of ``spool`` (its unbalance response), m."""
    f = json.loads(ds.attrs["spool_rpm"])[spool] / 60.0
    var = "spectrum" if start == "run_up" else "static_spectrum"
    return float(ds[var].sel(node=node, direction="y").sel(frequency=f, method="nearest"))


def sfd_efficiency_table(runs: dict, sfd: dict, node: int, spool: str, paper: dict | None = None) -> list:
    """Rows of Tables 6/7 against the no-oil runs.

    ``runs[speed][variant]`` holds the :func:`sfd_case` datasets at each evaluation speed
    (``"resonance"``: where the node of the engine without oil film peaks on a run-up;
    ``"paper"``: the paper's speed); ``paper`` the paper's efficiencies per parameter
    (``config/paper_tables.yaml``). Per speed: the peak-to-peak efficiency on the run-up branch
    (the tables' value), the same at ``spool``'s order, and the peak-to-peak one from the
    static start.
    """
    rows = []
    for step, spec in sfd["steps"].items():
        for i, val in enumerate(spec["values"]):
            row = dict(step=step, parameter=spec["key"], value_si=val)
            for speed, by_variant in runs.items():
                none, case = by_variant["none"], by_variant[f"{step}{i}"]
                a0, a = vibration_amplitude(none, node), vibration_amplitude(case, node)
                row[f"amplitude_{speed}_m"] = a
                row[f"amplitude_no_oil_{speed}_m"] = a0
                row[f"efficiency_{speed}_percent"] = round(100.0 * (1.0 - a / a0), 2)
                o0, o = own_order_amplitude(none, node, spool), own_order_amplitude(case, node, spool)
                row[f"efficiency_{speed}_own_order_percent"] = round(100.0 * (1.0 - o / o0), 2)
                s0, s_ = vibration_amplitude(none, node, "static"), vibration_amplitude(case, node, "static")
                row[f"amplitude_no_oil_{speed}_static_m"] = s0
                row[f"efficiency_{speed}_static_percent"] = round(100.0 * (1.0 - s_ / s0), 2)
            if paper:
                vals = paper.get(spec["key"], [])
                row["paper_efficiency_percent"] = vals[i] if i < len(vals) else float("nan")
            rows.append(row)
    return rows


def no_oil_branches(runs: dict, node: int) -> dict:
    """Per evaluation speed, the no-oil engine's peak-to-peak on the run-up and from the static
    start, and whether they are two coexisting responses (differing by more than 10 %)."""
    out = {}
    for speed, by_variant in runs.items():
        up, st = (vibration_amplitude(by_variant["none"], node, s) for s in SFD_STARTS)
        out[speed] = dict(run_up=up, static=st, coexist=bool(abs(up - st) > 0.1 * max(up, st)))
    return out


def sfd_agreement(rows: list, speed: str) -> dict:
    """How close the efficiencies at one evaluation speed are to the paper's: how many are within
    10 points, and for how many steps the trend (last value minus first) has the paper's sign."""
    ok = [r for r in rows if np.isfinite(r.get("paper_efficiency_percent", np.nan))]
    within = sum(abs(r[f"efficiency_{speed}_percent"] - r["paper_efficiency_percent"]) <= 10.0 for r in ok)
    trends = same = 0
    for step in dict.fromkeys(r["step"] for r in ok):
        sel = [r for r in ok if r["step"] == step]
        ours = sel[-1][f"efficiency_{speed}_percent"] - sel[0][f"efficiency_{speed}_percent"]
        paper = sel[-1]["paper_efficiency_percent"] - sel[0]["paper_efficiency_percent"]
        trends += 1
        same += bool(np.sign(ours) == np.sign(paper))
    return dict(within_10_points=int(within), compared=len(ok), trends_same_sign=int(same), trends=trends)


def write_sfd_table(rows: list, path, target: str, node: int, speeds: dict, branches: dict | None = None) -> None:
    """``speeds``: evaluation name -> (reference rpm, text saying where it comes from);
    ``branches``: :func:`no_oil_branches`."""
    lines = [f"vibration reduction efficiency of {target}, node {node}; every case reached its speed by a run-up "
             f"(efficiency_<speed>_percent, _own_order_percent) and, for comparison, from the static equilibrium "
             f"at that speed (_static_percent)"]
    for name, (rpm, text) in speeds.items():
        lines.append(f"efficiency_{name}_percent at rotor1 {rpm:.0f} rpm: {text}")
        if branches and name in branches:
            b = branches[name]
            lines.append(f"  without oil film: {b['run_up'] * 1e6:.2f} um peak-to-peak on the run-up, "
                         f"{b['static'] * 1e6:.2f} um from the static start: "
                         + ("two coexisting responses (the run-up's is the upper branch where it is larger)"
                            if b["coexist"] else "the same response"))
        if "paper_efficiency_percent" in rows[0]:
            a = sfd_agreement(rows, name)
            lines.append(f"  against the paper's values: {a['within_10_points']} of {a['compared']} within 10 points, "
                         f"{a['trends_same_sign']} of {a['trends']} trends with the paper's sign")
    lines.append("efficiency = 1 - A/A0; A = steady peak-to-peak y displacement with the SFDs, "
                 "A0 = the same without oil film (no SFD, squirrel cages kept)")
    write_csv(path, rows, list(rows[0]), lines)
