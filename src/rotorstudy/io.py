"""Results as xarray datasets with units and provenance, written atomically to netCDF."""
from __future__ import annotations

import datetime as _dt
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__
from .analysis.regimes import REGIMES, VERDICTS
from .analysis.signals import amplitude_spectrum, peak_to_peak, poincare_section
from .solver.schemes import time_scheme


#: the project's root directory when rotorstudy runs from its source tree (src/rotorstudy)
PROJECT_ROOT = Path(__file__).resolve().parents[2]


def project_path(path) -> str:
    """``path`` relative to the project root when it lies inside it (results stay valid when
    the project moves), else as given."""
    p = Path(path)
    try:
        return p.resolve().relative_to(PROJECT_ROOT).as_posix()
    except (ValueError, OSError):
        return str(path)


_REVISION = None


def code_revision() -> str:
    """The git commit of the source tree rotorstudy runs from, ``+dirty`` if its ``src/`` has
    uncommitted changes; ``unknown`` outside a git checkout."""
    global _REVISION
    if _REVISION is None:
        import subprocess

        try:
            head = subprocess.run(["git", "-C", str(PROJECT_ROOT), "rev-parse", "HEAD"], capture_output=True,
                                  text=True, timeout=10)
            dirty = subprocess.run(["git", "-C", str(PROJECT_ROOT), "status", "--porcelain", "--", "src"],
                                   capture_output=True, text=True, timeout=10)
            ok = head.returncode == 0 and (PROJECT_ROOT / "src" / "rotorstudy").is_dir()
            _REVISION = (head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")) if ok else "unknown"
        except (OSError, subprocess.SubprocessError):
            _REVISION = "unknown"
    return _REVISION


def case_provenance(case, engine, extra: dict | None = None) -> dict:
    """The attributes that say where a result comes from, for every dataset rotorstudy writes:
    the package version and code revision, the case (its name, file, hash and YAML, paths
    relative to the project), the engine file and its hash, the integration settings, the
    model (full or reduced), the time and the conventions; ``extra`` added on top."""
    created = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    model = ("full assembled model" if case.reduction is None else
             f"reduced: fixed-interface component modes up to {float(case.reduction['max_frequency']):g} Hz")
    attrs = {
        "rotorstudy_version": __version__,
        "code_revision": code_revision(),
        "case_name": case.name,
        "case_file": project_path(case.source_path),
        "case_sha256": case.sha256,
        "case_yaml": case.source_text.replace(case.engine_path, project_path(case.engine_path)),
        "engine_file": project_path(engine.path),
        "engine_sha256": engine.sha256,
        "reference_spool": _reference_spool(engine),
        "integrator": f"{time_scheme(case.integration).describe()}, Newton on the link coordinates",
        "integration": json.dumps(case.integration.as_dict(), sort_keys=True),
        "model": model,
        "created_utc": created,
        "frame_conventions": "SI units; x, y lateral, y up (gravity along -y); spin about +z",
        "Conventions": "CF-1.11",
        "title": f"rotorstudy result of case {case.name} on engine {Path(engine.path).name}",
        "history": f"{created} created by rotorstudy {__version__} (code revision {code_revision()})",
        "institution": "rotorstudy",
        "source": "numerical simulation: finite-element rotor model, generalized-alpha time integration",
    }
    if extra:
        attrs.update(extra)
    return attrs


def _reference_spool(engine) -> str:
    from .engine.kinematics import reference_spool

    return reference_spool(engine)


def reference_spool(ds) -> str:
    """The name of the spool a dataset's speeds are given in (its ``reference_spool``
    attribute; datasets written before it: the reference spool)."""
    return str(ds.attrs.get("reference_spool", "the reference spool"))


def provenance(system, extra: dict | None = None) -> dict:
    """:func:`case_provenance` of a system's case and engine, with its model's size."""
    return case_provenance(system.case, system.engine, {"model_coordinates": int(system.n), **(extra or {})})


def operating_point_dataset(system, record) -> xr.Dataset:
    """Time histories, orbits, Poincare sections and spectra of one operating point."""
    from .solver.operating_point import section_clocks  # here: the figure and table jobs need not import the solver

    nodes = sorted({k[0] for k in record.dofs})
    t = record.t
    shape = (len(t), len(nodes), 2)
    q = np.zeros(shape)
    v = np.zeros(shape)
    for j, (node, d) in enumerate(record.dofs):
        q[:, nodes.index(node), "xy".index(d)] = record.q[:, j]
        v[:, nodes.index(node), "xy".index(d)] = record.v[:, j]
    ds = xr.Dataset(
        coords={
            "time": ("time", t, {"units": "s", "long_name": "time"}),
            "node": ("node", np.array(nodes), {"long_name": "node id of the engine file"}),
            "direction": ("direction", np.array(["x", "y"]), {"long_name": "lateral direction"}),
        }
    )
    ds["displacement"] = (("time", "node", "direction"), q, {"units": "m", "long_name": "displacement"})
    ds["velocity"] = (("time", "node", "direction"), v, {"units": "m/s", "long_name": "velocity"})
    ds["peak_to_peak"] = (("node", "direction"), peak_to_peak(q),
                          {"units": "m", "long_name": "steady-state peak-to-peak displacement"})
    f, amp = amplitude_spectrum(t, q.reshape(len(t), -1))
    ds = ds.assign_coords(frequency=("frequency", f, {"units": "Hz", "long_name": "frequency"}))
    ds["spectrum"] = (("frequency", "node", "direction"), amp.reshape(len(f), len(nodes), 2),
                      {"units": "m", "long_name": "amplitude spectrum (Hann window, coherent gain removed)"})
    what = {"common": "common period of the spools", "forcing": "forcing period"}
    for label, (omega, phase) in section_clocks(system, record).items():
        ts, xs, _ = poincare_section(t, q.reshape(len(t), -1), v.reshape(len(t), -1), omega, phase)
        dim = f"sample_{label}"
        ds = ds.assign_coords({f"poincare_time_{label}": (dim, ts, {"units": "s"})})
        ds[f"poincare_{label}"] = ((dim, "node", "direction"), xs.reshape(len(ts), len(nodes), 2),
                                   {"units": "m", "long_name": f"Poincare section once per {what.get(label, 'revolution of ' + label)}"})
    ds.attrs.update(provenance(system, {
        "reference_rpm": system.rpm,
        "spool_rpm": json.dumps({s: om * 60 / (2 * np.pi) for s, om in system.speeds.items()}),
        "time_step_s": system.dt,
        "steps_per_revolution": system.steps_per_revolution,
        "newton_iterations_per_step": record.newton_per_step,
        "sfd_eccentricity_peak": record.eps_peak,
        "links": ", ".join(system.links.names),
        "forcing_orders": json.dumps({k: float(val) for k, val in system.forcing_orders().items()}),
        "vc_orders": json.dumps(system.vc_orders()),
        **({f"settling_{k}": val for k, val in record.settling.as_attrs().items()} if record.settling else {}),
    }))
    return ds


def spool_speed_per_rpm(sweep: xr.Dataset, spool: str) -> float:
    """The speed of ``spool`` per reference-spool rpm in a gathered sweep (its ``rpm_<spool>``)."""
    return float(sweep[f"rpm_{spool}"].isel(branch=0).values[0] / sweep["rpm"].values[0])


def unsettled(ds: xr.Dataset) -> np.ndarray:
    """Where a sweep's steady-state test reached the transient's cap without a verdict (neither
    settled nor steady), diverged speeds excluded: the points the figures and tables mark."""
    if "verdict" in ds:
        loose = ds["verdict"].values == VERDICTS.index("unsettled")
    elif "settled" in ds:  # datasets written before the verdicts
        loose = ds["settled"].values == 0
    else:
        return np.zeros(ds["diverged"].shape, bool)
    return loose & ~ds["diverged"].values.astype(bool)




@dataclass(frozen=True)
class Variable:
    """A variable of the datasets rotorstudy writes, declared once: its dimensions, units
    (None: a flag without units), meaning (a template: ``{n_max}`` and the like are filled in
    by :func:`sweep_variable`) and, for coded variables, the meaning of each code."""

    dims: tuple
    units: str | None
    long_name: str
    flags: tuple = ()

    def attrs(self, dtype=np.int32, **fields) -> dict:
        out = {} if self.units is None else {"units": self.units}
        out["long_name"] = self.long_name.format(**fields)
        if self.flags:
            out.update(flag_values=np.arange(len(self.flags), dtype=dtype), flag_meanings=" ".join(self.flags))
        return out


_PER_NODE = ("rpm", "node", "direction")

#: the variables of a sweep chunk (:func:`rotorstudy.study.sweep.sweep_chunk`) and of a gathered
#: sweep (which adds the ``branch`` dimension in front), besides the families ``poincare_<label>``
#: (:func:`poincare_variable`) and ``rpm_<spool>`` (:func:`spool_rpm_variable`)
SWEEP_VARIABLES = {
    "peak_to_peak": Variable(_PER_NODE, "m", "steady peak-to-peak displacement"),
    "mean": Variable(_PER_NODE, "m", "steady mean displacement"),
    "poincare_period": Variable(("rpm", "node"), "1", "period of the response in forcing periods (0: none up to {n_max})"),
    "poincare_spread": Variable(("rpm", "node"), "1", "max |p[k+n] - p[k]| / peak-to-peak over samples n forcing "
                                                      "periods apart"),
    "incommensurate_peaks": Variable(("rpm", "node"), "1", "spectral peaks (y) not at multiples of f0/d, d <= 8 (-1: "
                                                           "record too short to tell)"),
    "zero_one_K": Variable(("rpm", "node"), "1", "0-1 test for chaos K (y, a few samples per revolution)"),
    "regime_code": Variable(("rpm", "node"), "1", "motion regime", tuple(REGIMES)),
    "spectrum": Variable(("rpm", "order", "node"), "m", "amplitude spectrum of y over the record (Hann window, mean "
                                                        "removed)"),
    "whirl_direction": Variable(("rpm", "node"), "1", "sense of whirl about the mean position: +1 forward (with the "
                                                      "spin), -1 backward"),
    "start_q": Variable(("rpm", "state_dof"), "m", "model coordinates at the start of this speed"),
    "start_v": Variable(("rpm", "state_dof"), "m/s", "their velocities"),
    "start_a": Variable(("rpm", "state_dof"), "m/s2", "their accelerations"),
    "start_angles": Variable(("rpm", "spool"), "rad", "spool angles at the start of this speed"),
    "start_time": Variable(("rpm",), "s", "time at the start of this speed"),
    "start_max_transient_revolutions": Variable(("rpm",), "1", "the transient cap of this speed, revolutions "
                                                               "(NaN: the case's max_transient_revolutions)"),
    "final_q": Variable(("state_dof",), "m", "model coordinates at the end of the chunk"),
    "final_v": Variable(("state_dof",), "m/s", "their velocities"),
    "final_a": Variable(("state_dof",), "m/s2", "their accelerations"),
    "final_angles": Variable(("spool",), "rad", "spool angles"),
    "settled": Variable(("rpm",), "1", "the motion repeats over the lag to the settle tolerance (verdict settled)"),
    "verdict": Variable(("rpm",), "1", "steady-state verdict: " + ", ".join(f"{i} {v}" for i, v in enumerate(VERDICTS)),
                        tuple(VERDICTS)),
    "transient_revolutions": Variable(("rpm",), "1", "revolutions of the reference spool integrated at this speed before "
                                                     "the record"),
    "settle_residual": Variable(("rpm",), "1", "last steady-state test: orbit residual max |q(t) - q(t - lag)| / "
                                               "peak-to-peak"),
    "settle_statistics_residual": Variable(("rpm",), "1", "last steady-state test: largest change of the window "
                                                          "max/min/mean / peak-to-peak"),
    "local_error_estimate": Variable(("rpm",), "1", "largest local error estimate of a step over the record "
                                                    "(Zienkiewicz-Xie, (beta - 1/6) dt^2 (a[n+1] - a[n])) / its "
                                                    "node's peak-to-peak"),
    "coordinate_residual": Variable(_PER_NODE, "1", "last steady-state test: each coordinate's orbit residual "
                                                    "max |q(t) - q(t - lag)| / its node's peak-to-peak (the largest is "
                                                    "settle_residual)"),
    "coordinate_statistics_residual": Variable(_PER_NODE, "1", "last steady-state test: each coordinate's largest "
                                                               "change of its window max/min/mean / its node's "
                                                               "peak-to-peak (the largest is settle_statistics_residual)"),
    "decay_time": Variable(("rpm",), "s", "decay time of the least-damped mode of the linearised engine at this speed "
                                          "(inf: an undamped mode, -inf: a growing one)"),
    "lag_revolutions": Variable(("rpm",), "1", "revolutions between the two windows the steady-state test compared"),
    "lyapunov_exponent": Variable(("rpm",), "1/s", "the chaos test: largest Lyapunov exponent of the state at this "
                                                   "speed (NaN: not tested; tested where the decay time leaves the "
                                                   "stationarity test no verdict before the cap)"),
    "lyapunov_standard_error": Variable(("rpm",), "1/s", "the chaos test: standard error of the exponent (its "
                                                         "windows' means)"),
    "time_step": Variable(("rpm",), "s", "integration time step used (steps_per_revolution, capped at max_time_step)"),
    "diverged": Variable(("rpm",), None, "the integration diverged at this speed (see attrs divergence_messages)"),
    "newton_per_step": Variable(("rpm",), "1", "Newton iterations per time step"),
    "steps": Variable(("rpm",), "1", "integrator time steps at this speed (transient and record)"),
    "newton_updates": Variable(("rpm",), "1", "Newton updates (solves with the Newton matrix) at this speed"),
    "link_evaluations": Variable(("rpm",), "1", "evaluations of all link forces at this speed"),
    "factorizations": Variable(("rpm",), "1", "LU factorizations of the Newton matrix at this speed"),
    "sfd_eps_peak": Variable(("rpm",), "1", "largest SFD eccentricity ratio"),
    "least_steps": Variable(("rpm",), "1", "the fewest steps at this speed after which the steady-state test's rules "
                                           "can give its verdict, whatever the motion (a motion steady from the first "
                                           "step takes that many to settle; -1: none)"),
}

#: the work counters of a run (:attr:`rotorstudy.solver.state.Record.work`), one variable each
WORK_COUNTS = ("steps", "newton_updates", "link_evaluations", "factorizations")

#: the steps the steady-state test's rules require at a speed for its verdict, against which
#: ``steps`` is measured (:meth:`rotorstudy.solver.steady_state._Plan.least_steps`)
LEAST_STEPS = "least_steps"

#: the steady-state test's values per speed (:class:`rotorstudy.solver.state.Settling`)
SETTLING_VARIABLES = ("settled", "verdict", "transient_revolutions", "settle_residual", "settle_statistics_residual",
                      "decay_time", "lag_revolutions", "time_step", "lyapunov_exponent", "lyapunov_standard_error")

#: the variables of a sweep chunk that carry its final state to the next chunk (not gathered)
FINAL_STATE_VARS = ("final_q", "final_v", "final_a", "final_angles")

_SECTION_NAMES = {"common": "common period of the spools", "forcing": "forcing period"}


def poincare_variable(label: str) -> Variable:
    """``poincare_<label>``: the sweep's Poincare section once per common period, per forcing
    period or per revolution of the spool ``label``."""
    what = _SECTION_NAMES.get(label, "revolution of " + label)
    return Variable(("rpm", f"sample_{label}", "node", "direction"), "m", f"Poincare section once per {what}")


def spool_rpm_variable(spool: str) -> Variable:
    """``rpm_<spool>``: the speed of a spool at each speed of the sweep."""
    return Variable(("rpm",), "rpm", f"speed of {spool}")


def sweep_variable(name: str, values, **fields) -> tuple:
    """``(dims, values, attrs)`` of the sweep variable ``name`` as declared (a family member
    ``poincare_<label>`` or ``rpm_<spool>`` too); ``fields`` fill its long name's template."""
    if name in SWEEP_VARIABLES:
        var = SWEEP_VARIABLES[name]
    elif name.startswith("poincare_"):
        var = poincare_variable(name[len("poincare_"):])
    elif name.startswith("rpm_"):
        var = spool_rpm_variable(name[len("rpm_"):])
    else:
        raise KeyError(f"{name!r} is not a declared sweep variable (rotorstudy.io.SWEEP_VARIABLES)")
    values = np.asarray(values)
    return var.dims, values, var.attrs(dtype=values.dtype if values.dtype.kind in "iu" else np.int32, **fields)


def order_amplitude(sweep: xr.Dataset, node: int, order: float) -> np.ndarray:
    """A sweep's y amplitude at ``order`` (of the reference spool) per speed, m: the node's
    response at that order, from the stored order spectra."""
    sel = sweep["spectrum"].sel(node=node)
    return sel.sel(order=order, method="nearest").values


def without_final_state(ds: xr.Dataset) -> xr.Dataset:
    """A chunk without the state it carries to the next chunk, and without the index
    coordinates that only that state used."""
    ds = ds.drop_vars([v for v in FINAL_STATE_VARS if v in ds])
    unused = [c for c in ds.coords if c in ds.dims and not any(c in ds[v].dims for v in ds.data_vars)]
    return ds.drop_vars(unused)


def gather_sweep(paths_by_branch: dict, study_config: dict | None = None) -> xr.Dataset:
    """Concatenate chunk datasets along speed (sorted) and the branches (run-up, run-down); with
    ``study_config`` (the workflow config) stored as YAML in the ``study_config`` attribute."""
    per_branch = []
    messages = []
    for branch, paths in paths_by_branch.items():
        parts = [read_dataset(p) for p in paths]
        parts = [without_final_state(d) for d in parts]
        messages += [m for d in parts for m in d.attrs.get("divergence_messages", "").split("\n") if m]
        per_branch.append(xr.concat(parts, dim="rpm", combine_attrs="override").sortby("rpm"))
    ds = xr.concat(per_branch, dim="branch", combine_attrs="override")
    ds = ds.assign_coords(branch=("branch", list(paths_by_branch), {"long_name": "sweep direction"}))
    ds.attrs["chunks"] = sum(len(p) for p in paths_by_branch.values())
    ds.attrs["divergence_messages"] = "\n".join(messages)
    if study_config is not None:
        import yaml

        ds.attrs["study_config"] = yaml.safe_dump(_plain(study_config), sort_keys=False)
    return ds


def _plain(value):
    """A config as plain dicts, lists and scalars (Snakemake's config may hold its own types)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


#: long names of the coordinates rotorstudy's datasets use (CF: every coordinate says what it is)
COORDINATE_NAMES = {
    "rpm": "reference spool speed", "node": "node id of the engine file", "direction": "lateral direction",
    "order": "frequency in orders of the reference spool's speed", "branch": "sweep direction", "time": "time",
    "frequency": "frequency", "multiplier": "rank by modulus", "spool": "spool", "sweep": "sweep",
}


#: the nominal date the simulated time counts from (CF asks a time coordinate for ``<unit> since
#: <date>``; a simulation has no calendar date: this date stands for the start of the run)
TIME_EPOCH = "1970-01-01 00:00:00"
TIME_UNITS = f"seconds since {TIME_EPOCH}"
#: the meanings of the 0/1 flag variables rotorstudy writes (CF: a flag says what its values mean)
FLAG_MEANINGS = {
    "diverged": "finished diverged", "converged": "not_converged converged", "stable": "unstable stable",
    "restarted": "from_the_branch from_the_settled_integration",
}
#: the attribute that marks a dimension whose labels (strings in memory) are written as flag values
LABELS_ATTR = "labels_are_flag_meanings"


def cf_dataset(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` as CF-1.11 asks (compliance-checker's cf:1.11 test: no error): every dimension with
    a coordinate (an index where it has none) and every coordinate with a long name; an index
    or node-number coordinate with units ``1``; a string-labelled dimension (``branch``,
    ``direction``) as integer flag values with the labels as its ``flag_meanings``; a 0/1 flag
    with its flag values and meanings; ``time`` as ``seconds since`` the start of the run
    (:data:`TIME_UNITS`) and last among its variables' dimensions (CF's T, Z, Y, X order, other
    dimensions to the left). :func:`read_dataset` undoes what is not CF's alone."""
    ds = ds.copy()
    for dim in ds.dims:
        if dim not in ds.coords:
            ds = ds.assign_coords({dim: (dim, np.arange(ds.sizes[dim]), {"long_name": f"index along {dim}"})})
    for name in ds.coords:
        attrs = ds[name].attrs
        if "long_name" not in attrs:
            label = COORDINATE_NAMES.get(name) or (f"time of the Poincare sample ({name[len('poincare_time_'):]})"
                                                   if name.startswith("poincare_time_") else name.replace("_", " "))
            ds[name].attrs["long_name"] = label
    for dim in list(ds.dims):
        coord = ds[dim]
        if coord.dtype.kind in "USO":
            labels = [str(v) for v in coord.values]
            if any(not lab or any(c.isspace() for c in lab) for lab in labels):
                raise ValueError(f"dimension {dim!r}: labels {labels} cannot be CF flag meanings (a label is empty or "
                                 "holds a space)")
            attrs = dict(coord.attrs, flag_values=np.arange(len(labels), dtype=np.int32),
                         flag_meanings=" ".join(labels), **{LABELS_ATTR: 1})
            ds = ds.assign_coords({dim: (dim, np.arange(len(labels), dtype=np.int32), attrs)})
        elif coord.dtype.kind in "iu" and "units" not in coord.attrs:
            ds[dim].attrs["units"] = "1"
    for name, var in ds.data_vars.items():
        if var.dtype in (np.int8, np.bool_) and "units" not in var.attrs and "flag_meanings" not in var.attrs:
            var.attrs["flag_values"] = np.array([0, 1], dtype=np.int8)
            var.attrs["flag_meanings"] = FLAG_MEANINGS.get(name, "no yes")
    if "time" in ds.coords:
        ds["time"].attrs.update(standard_name="time", units=TIME_UNITS, calendar="standard",
                                units_metadata="leap_seconds: none",
                                comment="simulated time; its date stands for the start of the run")
        ds = ds.transpose(..., "time")
    return ds


def decoded(ds: xr.Dataset) -> xr.Dataset:
    """A dataset as read from a rotorstudy netCDF file, as rotorstudy made it in memory: labelled
    dimensions back to their string labels, ``time`` in plain seconds and first among its
    variables' dimensions (the inverse of the parts of :func:`cf_dataset` that are CF's alone)."""
    for dim in list(ds.dims):
        attrs = ds[dim].attrs if dim in ds.coords else {}
        if attrs.get(LABELS_ATTR):
            labels = np.array(str(attrs["flag_meanings"]).split())
            rest = {k: v for k, v in attrs.items() if k not in ("flag_values", "flag_meanings", LABELS_ATTR)}
            ds = ds.assign_coords({dim: (dim, labels[np.asarray(ds[dim].values, int)], rest)})
    if "time" in ds.coords and str(ds["time"].attrs.get("units", "")).startswith("seconds since"):
        ds["time"].attrs.update(units="s")
        for key in ("calendar", "units_metadata", "comment"):
            ds["time"].attrs.pop(key, None)
        ds = ds.transpose("time", ...)
    return ds


def read_dataset(path) -> xr.Dataset:
    """A rotorstudy netCDF file, loaded whole, as rotorstudy wrote it (:func:`decoded`): the one
    reader of the project's results (plain ``xarray.load_dataset`` would turn its time into
    dates and its labelled dimensions into numbers)."""
    return decoded(xr.load_dataset(path, decode_times=False))


def write_netcdf(ds: xr.Dataset, path) -> None:
    """Write a dataset so that ``path`` either holds the whole result or does not exist, as
    :func:`cf_dataset` makes it and with no fill value on its coordinates."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    ds = cf_dataset(ds)
    encoding = {name: {"_FillValue": None} for name in ds.coords if ds[name].dtype.kind in "fc"}
    try:
        ds.to_netcdf(tmp, encoding=encoding)
        tmp.replace(path)
    finally:
        if tmp.exists():
            tmp.unlink()


def log_to(path) -> None:
    """Send this process's stdout and stderr to a log file (workflow scripts)."""
    fh = open(path, "w", buffering=1)
    sys.stdout = sys.stderr = fh


def read_csv(path) -> list:
    """The rows (dicts of strings) of a CSV written by :func:`write_csv`, its ``#`` lines skipped."""
    import csv

    with open(path, newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def write_text(path, text: str) -> None:
    """Write a text file (a markdown table, say) atomically, its folder made if missing."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def write_csv(path, rows: list, fieldnames: list, comments: list) -> None:
    """Write ``rows`` (dicts) as CSV under ``# comment`` header lines, atomically."""
    import csv

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", newline="") as fh:
        for line in comments:
            fh.write(f"# {line}\n")
        w = csv.DictWriter(fh, fieldnames=fieldnames)
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)
