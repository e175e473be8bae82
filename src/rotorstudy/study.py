"""Studies from the workflow config: cases, speed grids, sweep chunks, gathering, SFD efficiency.

The Snakemake scripts only read their ``snakemake`` object and call these
functions; everything a study does is here, testable without Snakemake.
"""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__
from .analysis.regimes import REGIMES, classify, incommensurate_peaks, poincare_period, zero_one_test
from .analysis.signals import amplitude_spectrum, common_period_revolutions, peak_to_peak, poincare_section
from .engine.modal import RPM, spool_speeds
from .engine.model import load_engine, validate_against_schema
from .io import write_csv
from .solver import (SimulationError, build_system, case_from_dict, restart_state, run_operating_point,
                     start_state)
from .yamlio import load_yaml


class ConfigError(ValueError):
    """A workflow config that cannot be run; the message names the key."""


def deep_merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in (over or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def validate_config(config: dict, schema_path, filename: str = "config/config.yaml") -> None:
    """Check the workflow config against its JSON schema and its cross references."""
    schema = load_yaml(Path(schema_path).read_bytes())
    validate_against_schema(config, schema, filename, ConfigError)
    groups = config["support_groups"]
    for where, block in [(f"studies.{k}", v) for k, v in config["studies"].items()] + [
        ("vc", config["vc"]), ("sfd", config["sfd"])]:
        g = block.get("group")
        if g is not None and g not in groups:
            raise ConfigError(f"{filename}: {where}.group: unknown support group {g!r}; allowed: {', '.join(groups)}")
    figures = [f for s in config["studies"].values() for f in s["figures"]]
    dup = {f for f in figures if figures.count(f) > 1}
    if dup:
        raise ConfigError(f"{filename}: studies.*.figures: figure {sorted(dup)[0]} is drawn by two studies")


def case_dict(config: dict, block: dict, root: Path) -> dict:
    """The case mapping of a study block: defaults, support group, the block's own keys."""
    doc = copy.deepcopy(config["defaults"])
    group = block.get("group")
    if group:
        springs = {name: {"kx": k, "ky": k} for name, k in config["support_groups"][group].items()}
        doc = deep_merge(doc, {"supports": {"springs": springs}})
    doc = deep_merge(doc, block.get("case", {}))
    doc["engine"] = str((root / config["engine"]).resolve())
    return doc


def speed_grid(config: dict) -> np.ndarray:
    sw = config["sweep"]
    n = int(round((sw["rpm_stop"] - sw["rpm_start"]) / sw["rpm_step"])) + 1
    return sw["rpm_start"] + sw["rpm_step"] * np.arange(n)


def branches(config: dict) -> list:
    d = config["sweep"].get("direction", "up")
    return ["up", "down"] if d == "both" else [d]


def chunk_ids(config: dict) -> list:
    n = len(speed_grid(config))
    size = int(config["sweep"]["chunk_size"])
    return list(range(int(np.ceil(n / size))))


def chunk_speeds(config: dict, branch: str, chunk: int) -> np.ndarray:
    grid = speed_grid(config)
    if branch == "down":
        grid = grid[::-1]
    size = int(config["sweep"]["chunk_size"])
    return grid[chunk * size:(chunk + 1) * size]


REGIME_DEFAULTS = {"rel_tol": 0.02, "floor_rel": 1e-3, "k_chaos": 0.8, "samples_per_revolution": 4}


def regime_indicators(t, q, section, f0, steps_per_revolution, settings) -> dict:
    """Regime indicators of one node at one speed (see :mod:`rotorstudy.analysis.regimes`).

    ``q`` is the node's (x, y) history (m), ``section`` its Poincare points
    once per common period (NaN-padded), ``f0`` the common forcing frequency (Hz).
    """
    scale = float(np.max(np.ptp(q, axis=0)))
    period, spread = poincare_period(section, scale, settings["rel_tol"])
    f, amp = amplitude_spectrum(t, q[:, 1])
    peaks = incommensurate_peaks(f, amp, f0, settings["floor_rel"])
    stride = max(1, steps_per_revolution // int(settings["samples_per_revolution"]))
    k01 = zero_one_test(q[::stride, 1])
    label = classify(period, k01, k_chaos=settings["k_chaos"])
    return {"poincare_period": period, "poincare_spread": spread, "incommensurate_peaks": peaks,
            "zero_one_K": k01, "regime_code": REGIMES.index(label)}


def sweep_chunk(case_doc: dict, rpms, first_transient: float, name: str, n_samples: int | None = None,
                classification: dict | None = None) -> xr.Dataset:
    """Run a chunk of speeds with continuation; return its sweep dataset.

    Each speed starts from the previous speed's final state (the first from
    the static equilibrium, with a longer transient), records the steady
    state, and keeps Poincare sections once per revolution of each spool and
    once per common period, and the peak-to-peak amplitude.
    """
    case = case_from_dict(dict(case_doc, name=name), name)
    engine = load_engine(case.engine_path, overrides=case.engine_overrides())
    nodes = list(case.record_nodes)
    record_revs = int(case.integration["record_revolutions"])
    common = common_period_revolutions(case.speed_ratio)
    n_max = n_samples or 2 * record_revs
    spools = list(engine.spools)
    out = {f"poincare_{s}": np.full((len(rpms), n_max, len(nodes), 2), np.nan) for s in spools}
    out["poincare_common"] = np.full((len(rpms), n_max, len(nodes), 2), np.nan)
    pp = np.zeros((len(rpms), len(nodes), 2))
    mean = np.zeros((len(rpms), len(nodes), 2))
    newton = np.zeros(len(rpms))
    eps_peak = np.zeros(len(rpms))
    settings = dict(REGIME_DEFAULTS, **(classification or {}))
    indicators = {
        "poincare_period": np.zeros((len(rpms), len(nodes)), dtype=np.int32),
        "poincare_spread": np.full((len(rpms), len(nodes)), np.nan),
        "incommensurate_peaks": np.zeros((len(rpms), len(nodes)), dtype=np.int32),
        "zero_one_K": np.full((len(rpms), len(nodes)), np.nan),
        "regime_code": np.full((len(rpms), len(nodes)), REGIMES.index("diverged"), dtype=np.int32),
    }
    diverged = np.zeros(len(rpms), dtype=bool)
    messages = []
    state = None
    system = None
    for i, rpm in enumerate(rpms):
        system = build_system(case, float(rpm), engine=engine, like=system)
        if state is None:
            state = start_state(system)
            transient = first_transient
        else:
            state = restart_state(system, state)
            transient = None
        try:
            rec, state = run_operating_point(system, state, transient_revolutions=transient)
        except SimulationError as exc:
            # one diverging speed must not cost the sweep: mark it, log it, and start
            # the next speed afresh from the static equilibrium
            diverged[i] = True
            messages.append(str(exc))
            print(f"warning: {exc}; speed marked as diverged, next speed restarts from static equilibrium")
            pp[i] = mean[i] = np.nan
            state = None
            continue
        q = rec.q.reshape(len(rec.t), len(nodes), 2)
        pp[i] = peak_to_peak(q)
        mean[i] = q.mean(axis=0)
        newton[i] = rec.newton_per_step
        eps_peak[i] = rec.eps_peak
        flat_q, flat_v = rec.q, rec.v
        for label, om in system.poincare_speeds().items():
            _, xs, _ = poincare_section(rec.t, flat_q, flat_v, om)
            k = min(len(xs), n_max)
            out[f"poincare_{label}"][i, :k] = xs[:k].reshape(k, len(nodes), 2)
        section = out["poincare_common" if common is not None else f"poincare_{spools[0]}"][i]
        f0 = system.speeds[spools[0]] / (2 * np.pi) / (common or 1)
        for j in range(len(nodes)):
            ind = regime_indicators(rec.t, q[:, j, :], section[:, j, :], f0, system.steps_per_revolution, settings)
            for key, val in ind.items():
                indicators[key][i, j] = val
    ds = xr.Dataset(coords={
        "rpm": ("rpm", np.asarray(rpms, float), {"units": "rpm", "long_name": "rotor1 (reference spool) speed"}),
        "sample": ("sample", np.arange(n_max), {"long_name": "Poincare section index"}),
        "node": ("node", np.array(nodes)),
        "direction": ("direction", np.array(["x", "y"])),
    })
    for k, v in out.items():
        label = k[len("poincare_"):]
        ds[k] = (("rpm", "sample", "node", "direction"), v,
                 {"units": "m", "long_name": f"Poincare section once per {'common period' if label == 'common' else 'revolution of ' + label}"})
    ds["peak_to_peak"] = (("rpm", "node", "direction"), pp, {"units": "m", "long_name": "steady peak-to-peak displacement"})
    ds["mean"] = (("rpm", "node", "direction"), mean, {"units": "m", "long_name": "steady mean displacement"})
    attrs = {
        "poincare_period": {"units": "1", "long_name": "period of the Poincare set in common periods (0: none up to 8)"},
        "poincare_spread": {"units": "1", "long_name": "max |p[k+n] - p[k]| / peak-to-peak for that period"},
        "incommensurate_peaks": {"units": "1", "long_name": "spectral peaks (y) not at multiples of f0/d, d <= 8"},
        "zero_one_K": {"units": "1", "long_name": "0-1 test for chaos K (y, a few samples per revolution)"},
        "regime_code": {"units": "1", "long_name": "motion regime", "flag_values": np.arange(len(REGIMES), dtype=np.int32),
                        "flag_meanings": " ".join(REGIMES)},
    }
    for key, val in indicators.items():
        ds[key] = (("rpm", "node"), val, attrs[key])
    ds.attrs["classification"] = json.dumps(settings, sort_keys=True)
    ds["diverged"] = ("rpm", diverged, {"long_name": "the integration diverged at this speed (see attrs divergence_messages)"})
    ds["newton_per_step"] = ("rpm", newton, {"units": "1", "long_name": "Newton iterations per time step"})
    ds["sfd_eps_peak"] = ("rpm", eps_peak, {"units": "1", "long_name": "largest SFD eccentricity ratio"})
    for s in spools:
        per_rpm = spool_speeds(engine, 1.0, case.speed_ratio)[s] / RPM
        ds["rpm_" + s] = ("rpm", np.asarray(rpms, float) * per_rpm, {"units": "rpm", "long_name": f"speed of {s}"})
    ds.attrs.update({
        "study": name, "rotorstudy_version": __version__, "case_yaml": case.source_text,
        "engine_file": engine.path, "engine_sha256": engine.sha256,
        "speed_ratio": float(case.speed_ratio) if case.speed_ratio is not None else float("nan"),
        "common_period_revolutions": -1 if common is None else int(common),
        "integration": json.dumps(case.integration, sort_keys=True),
        "first_transient_revolutions": float(first_transient),
        "divergence_messages": "\n".join(messages),
        "units": "SI; rpm for speeds",
    })
    return ds


def gather(paths_by_branch: dict) -> xr.Dataset:
    """Concatenate chunk datasets along speed (sorted) and the branches (run-up, run-down)."""
    per_branch = []
    messages = []
    for branch, paths in paths_by_branch.items():
        parts = [xr.load_dataset(p) for p in paths]
        messages += [m for d in parts for m in d.attrs.get("divergence_messages", "").split("\n") if m]
        per_branch.append(xr.concat(parts, dim="rpm", combine_attrs="override").sortby("rpm"))
    ds = xr.concat(per_branch, dim="branch", combine_attrs="override")
    ds = ds.assign_coords(branch=("branch", list(paths_by_branch), {"long_name": "sweep direction"}))
    ds.attrs["chunks"] = sum(len(p) for p in paths_by_branch.values())
    ds.attrs["divergence_messages"] = "\n".join(messages)
    return ds


def sfd_variants(config: dict) -> list:
    """(step, index, value, sfd overrides) for every SFD variant, plus the no-oil baseline."""
    out = [("none", 0, 0.0, None)]
    for step, spec in config["sfd"]["steps"].items():
        for i, val in enumerate(spec["values"]):
            over = dict(spec["fixed"])
            over[spec["key"]] = val
            out.append((step, i, float(val), over))
    return out


def sfd_case_dict(config: dict, root: Path, variant: str) -> dict:
    """Case of one SFD variant, ``"none"`` (no oil film) or ``"<step><index>"``."""
    doc = case_dict(config, config["sfd"], root)
    if variant == "none":
        doc = deep_merge(doc, {"supports": {"sfds": []}})
        return doc
    step, idx = variant[0], int(variant[1:])
    spec = config["sfd"]["steps"][step]
    over = dict(spec["fixed"])
    over[spec["key"]] = spec["values"][idx]
    return deep_merge(doc, {"sfd": over})


def sfd_target_rpm(config: dict, target: str) -> float:
    t = config["sfd"]["targets"][target]
    if "rpm" in t:
        return float(t["rpm"])
    ratio = config["defaults"].get("speed_ratio", 1.0)
    return float(t["rpm_rotor2"]) * ratio


def vibration_amplitude(ds: xr.Dataset, node: int) -> float:
    """The amplitude the SFD efficiency is measured on: steady peak-to-peak y displacement, m."""
    return float(ds["peak_to_peak"].sel(node=node, direction="y"))


def sfd_efficiency_table(runs: dict, sfd: dict, node: int) -> list:
    """Rows (step, parameter, value, amplitude, efficiency) against the no-oil run ``runs['none']``."""
    a0 = vibration_amplitude(runs["none"], node)
    rows = []
    for step, spec in sfd["steps"].items():
        for i, val in enumerate(spec["values"]):
            a = vibration_amplitude(runs[f"{step}{i}"], node)
            rows.append(dict(step=step, parameter=spec["key"], value_si=val, amplitude_m=a,
                             amplitude_no_oil_m=a0, efficiency_percent=100.0 * (1.0 - a / a0)))
    return rows


def write_sfd_table(rows: list, path, target: str, node: int, rpm: float) -> None:
    write_csv(path, rows, list(rows[0]), [
        f"vibration reduction efficiency of {target}, node {node}, rotor1 {rpm:.0f} rpm",
        "efficiency = 1 - A/A0; A = steady peak-to-peak y displacement with the SFDs, "
        "A0 = the same without oil film (no SFD, squirrel cages kept)"])
