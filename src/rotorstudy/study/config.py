"""The workflow config: its checks, the studies it expands into, their speed grids and chunks,
the case of each study and SFD variant.

NumPy and :mod:`rotorstudy.yamlio` only at import: Snakemake builds the study's DAG from these
functions without importing the solver or Numba (the engine checks of :func:`validate_config`
import the engine and case readers when they run).
"""
from __future__ import annotations

import copy
import json
import os
from pathlib import Path

import numpy as np

from ..yamlio import key_path, load_yaml, non_finite_numbers, raise_problems, schema_problems, yaml_error
from .plausible import plausibility_problems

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


#: the paper's study config, relative to the project root
PAPER_CONFIG = Path("config") / "config.yaml"


def results_directory(config: dict, config_files, root) -> str:
    """The directory a study writes its results to, relative to the working directory.

    The config's ``results`` key when it has one; ``results`` for the paper's config alone
    (``config_files`` empty or ``config/config.yaml`` of the project at ``root``); otherwise
    ``results/<stem of the last config file>``, so that another study, or the paper's with
    changes merged over it, never overwrites the paper's results and summary tables.
    """
    if "results" in config:
        return str(config["results"])
    files = [Path(f) for f in config_files]
    if not files or (len(files) == 1 and files[0].resolve() == (Path(root) / PAPER_CONFIG).resolve()):
        return "results"
    return f"results/{files[-1].stem}"


#: the most speeds one sweep may have (a typo guard: rpm_step 0.01 would build millions of jobs' speeds)
MAX_SWEEP_SPEEDS = 20000


def validate_config(config: dict, schema_path, filename: str = "config/config.yaml", root=None,
                    sources=None) -> None:
    """Check the workflow config before any job runs; every problem at once, one line each.

    The JSON schema; duplicate keys in the files ``sources`` (default: ``filename``; Snakemake's
    reader keeps the last), ``filename`` naming them all in the messages; the case
    keys of ``defaults`` and of every study, map variant, ``vc`` and ``sfd`` block against the
    case schema; support groups; every study's speed grid; and, against the engine (``root``:
    the directory the config's ``engine`` path is relative to), every SFD, spring, node and
    spool that a case or figure names.
    """
    from ..solver.case import CASE_SCHEMA

    for source in (sources if sources is not None else [filename]):
        path = Path(source)
        if path.is_file():
            try:
                load_yaml(path.read_bytes())
            except Exception as exc:  # noqa: BLE001 - a YAML error of any kind, reported with the file
                raise ConfigError(yaml_error(source, exc)) from exc
    schema = load_yaml(Path(schema_path).read_bytes())
    problems = schema_problems(config, schema, finite=False)
    if problems:  # the checks below read the structure the schema guarantees
        raise_problems(filename, problems, ConfigError)
    problems = [f"{key_path(p)}: value {v!r} is not a finite number; allowed: finite numbers"
                for p, v in non_finite_numbers(config)]
    partial_case = {k: v for k, v in CASE_SCHEMA.items() if k != "required"}
    groups = config["support_groups"]
    blocks = [(f"studies.{k}", v) for k, v in config["studies"].items()]
    blocks += [(k, config[k]) for k in ("vc", "sfd") if k in config]
    problems += schema_problems(config["defaults"], partial_case, ("defaults",))
    allowed = set(config.get("allow_implausible") or [])
    problems += plausibility_problems(config["defaults"], ("defaults",), allowed)
    for m, spec in (config.get("maps") or {}).items():
        blocks += [(f"maps.{m}.variants.{v}", b) for v, b in spec["variants"].items()]
        # the map's values are the case key's values: the same ranges
        as_case = {}
        *head, last = spec["parameter"]["key"].split(".")
        node = as_case
        for k in head:
            node = node.setdefault(k, {})
        for i, value in enumerate(spec["parameter"]["values"]):
            node[last] = value
            key = f"maps.{m}.parameter.values[{i}]"
            if key not in allowed:
                problems += [p.replace(f"maps.{m}.parameter.{spec['parameter']['key']}", key)
                             for p in plausibility_problems(as_case, ("maps", m, "parameter"), set())]
    for where, block in blocks:
        problems += schema_problems(block.get("case", {}), partial_case, (*where.split("."), "case"))
        problems += plausibility_problems(block.get("case", {}), (*where.split("."), "case"), allowed)
        g = block.get("group")
        if g is not None and g not in groups:
            problems.append(f"{where}.group: unknown support group {g!r}; allowed: {', '.join(groups)}")
    for study, block in all_studies(config).items():
        sw = sweep_settings(config, study)
        if not all(np.isfinite(float(sw[k])) for k in ("rpm_start", "rpm_stop", "rpm_step")):
            continue  # reported above
        if not block.get("sweep"):
            where = "sweep"
        elif study in config["studies"]:
            where = f"studies.{study}.sweep"
        else:
            where = f"maps.{study.split('__')[0]}.sweep"
        span = (sw["rpm_stop"] - sw["rpm_start"]) / sw["rpm_step"]
        if span < 0:
            problems.append(f"{where}.rpm_stop: {sw['rpm_stop']!r} is below rpm_start ({sw['rpm_start']!r}); "
                            "allowed: rpm_stop >= rpm_start")
        elif span > MAX_SWEEP_SPEEDS:
            problems.append(f"{where}.rpm_step: {sw['rpm_step']!r} rpm makes {span:.3g} speeds; allowed: at most "
                            f"{MAX_SWEEP_SPEEDS} per sweep")
        elif abs(span - round(span)) > 1e-6:
            problems.append(f"{where}.rpm_stop: {sw['rpm_stop']!r} is not on the grid rpm_start + k rpm_step "
                            f"({sw['rpm_start']!r} + k {sw['rpm_step']!r}); allowed: e.g. "
                            f"{sw['rpm_start'] + np.floor(span) * sw['rpm_step']:g}")
    for study, opts in orbit_studies(config).items():
        where = f"orbits.studies.{study}"
        if study not in config["studies"]:
            problems.append(f"{where}: unknown study {study!r}; allowed: {', '.join(config['studies'])}")
        elif not config["studies"][study]["figures"]:
            problems.append(f"{where}: study {study!r} draws no figure (its first figure's node is used)")
        else:
            ratio = opts["rpm_step"] / float(sweep_settings(config, study)["rpm_step"])
            if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
                key = f"orbits.studies.{study}.rpm_step" if "rpm_step" in opts["given"] else "orbits.rpm_step"
                problems.append(f"{key}: {opts['rpm_step']!r} is not a whole multiple of "
                                f"study {study!r}'s rpm_step ({sweep_settings(config, study)['rpm_step']!r})")
            try:
                grid = speed_grid(config, study)
            except (ValueError, OverflowError):  # a sweep with no grid: its own problem is said above
                grid = np.zeros(0)
            for i, rpm in enumerate(opts["extra_rpm"] if len(grid) else []):
                if not np.isclose(grid, rpm, rtol=0, atol=1e-6).any():
                    problems.append(f"orbits.studies.{study}.extra_rpm[{i}]: {rpm!r} is not a speed of the study's "
                                    f"sweep; allowed: {grid[0]:g} to {grid[-1]:g} every "
                                    f"{sweep_settings(config, study)['rpm_step']:g} rpm")
    problems += _conclusions_problems(config, root)
    figures = [f for st in config["studies"].values() for f in st["figures"]]
    for f in sorted({f for f in figures if figures.count(f) > 1}):
        problems.append(f"studies.*.figures.{f}: drawn by two studies; allowed: one study per figure")
    if not problems and root is not None:
        problems += _engine_reference_problems(config, Path(root))
    raise_problems(filename, list(dict.fromkeys(problems)), ConfigError)


def _conclusions_problems(config: dict, root) -> list:
    """The ``conclusions`` block: each role names a study of this config, and the claims file
    exists (its contents are checked by the conclusions job's reader before it evaluates)."""
    block = config.get("conclusions")
    if not block:
        return []
    problems = [f"conclusions.roles.{role}: {name!r} is not a study of this config; allowed: "
                f"{', '.join(config['studies'])}" for role, name in block["roles"].items() if name not in config["studies"]]
    claims = Path(root or ".") / block["claims"]
    if not claims.is_file():
        problems.append(f"conclusions.claims: {block['claims']!r} is not a file (relative to the project root)")
    return problems + _ensemble_problems(config, root)


def _ensemble_problems(config: dict, root) -> list:
    """The ``ensemble`` block: its members file exists, and its coarse grid divides the speed
    range of every study the conclusions name."""
    block = config.get("ensemble")
    if not block:
        return []
    problems = []
    if not (Path(root or ".") / block["members"]).is_file():
        problems.append(f"ensemble.members: {block['members']!r} is not a file (relative to the project root)")
    if "sfd" not in config:
        problems.append("ensemble: needs the sfd block (each member's Tables 6-7); allowed: a config with sfd")
    step = float(block["sweep"]["rpm_step"])
    for study in sorted(set(config["conclusions"]["roles"].values()) & set(config["studies"])):
        sw = sweep_settings(config, study)
        span = (sw["rpm_stop"] - sw["rpm_start"]) / step
        if not np.isfinite(span):
            continue  # the sweep's own problem is reported
        if abs(span - round(span)) > 1e-6 or round(span) < 1:
            problems.append(f"ensemble.sweep.rpm_step: {step!r} does not divide study {study!r}'s speed range "
                            f"({sw['rpm_start']:g}-{sw['rpm_stop']:g} rpm); allowed: a divisor of "
                            f"{sw['rpm_stop'] - sw['rpm_start']:g}")
    return problems


def _config_key_of(config: dict, study: str) -> str:
    """Where a study of :func:`all_studies` is written in the config: ``studies.<name>``, or the
    map variant that a ``<map>__<variant>__<i>`` study expands from."""
    if study in config["studies"]:
        return f"studies.{study}"
    m, v, i = study.split("__")
    return f"maps.{m}.variants.{v} (parameter value {i})"


def _engine_reference_problems(config, root) -> list:
    """What the config's cases, figures, maps and targets name that the engine does not have."""
    from ..engine.model import EngineError, load_engine
    from ..solver.case import CaseError, case_from_dict, reference_problems

    problems, engines = [], {}
    blocks = [(_config_key_of(config, k), v) for k, v in all_studies(config).items()]
    blocks += [(k, config[k]) for k in ("vc", "sfd") if k in config]
    for where, block in blocks:
        try:
            case = case_from_dict(case_dict(config, block, root), where)
            key = json.dumps(case.engine_overrides(), sort_keys=True)
            if key not in engines:
                engines[key] = load_engine(case.engine_path, overrides=case.engine_overrides())
        except (CaseError, EngineError) as exc:
            problems.append(f"{where}: {exc}")
            continue
        problems += [f"{where} (defaults + group + case): {line}" for line in reference_problems(case, engines[key])]
    engine = next(iter(engines.values()), None)
    if engine is None:
        return problems

    def named(where, node=None, spool=None):
        """A node or spool that a figure, map or target names, against the engine."""
        if node is not None and node not in engine.node_z:
            problems.append(f"{where}{'' if spool is None else '.node'}: {node!r} is not in the engine; "
                            "allowed: a node of the engine")
        if spool is not None and spool not in engine.spools:
            problems.append(f"{where}.{'spool' if node is not None else 'rotor'}: {spool!r} is not a spool; "
                            f"allowed: {', '.join(engine.spools)}")

    for study, spec in config["studies"].items():
        for fig, f in spec["figures"].items():
            named(f"studies.{study}.figures.{fig}", f["node"], f["spool"])
    for m, spec in (config.get("maps") or {}).items():
        named(f"maps.{m}", spec["node"], spec["spool"])
    for fig, f in config.get("vc", {"figures": {}})["figures"].items():
        for i, n in enumerate(f["nodes"]):
            named(f"vc.figures.{fig}.nodes[{i}]", node=n)
        named(f"vc.figures.{fig}", spool=f["rotor"])
    for t, spec in config.get("sfd", {"targets": {}})["targets"].items():
        named(f"sfd.targets.{t}", spec["node"], spec["spool"])
    return problems


def orbit_studies(config: dict) -> dict:
    """The studies whose periodic orbits are shot (``config["orbits"]["studies"]``: names mapped
    to their own options, or to none), each with its ``rpm_step`` (its own, else
    ``orbits.rpm_step``), its ``steps_per_revolution`` (its own, else None: the study's) and the
    keys it ``given`` itself; ``extra_rpm``, speeds added to its grid (for instance where the
    paper names a bifurcation)."""
    spec = config.get("orbits") or {}
    out = {}
    for name, opts in (spec.get("studies") or {}).items():
        opts = opts or {}
        out[name] = dict(rpm_step=float(opts.get("rpm_step", spec.get("rpm_step", 0.0))),
                         steps_per_revolution=opts.get("steps_per_revolution"),
                         extra_rpm=[float(r) for r in opts.get("extra_rpm", [])], given=sorted(opts))
    return out


def orbit_speeds(config: dict, study: str) -> np.ndarray:
    """The speeds at which ``study``'s periodic orbits are shot: its sweep's grid every
    ``rpm_step`` rpm (:func:`orbit_studies`; a whole multiple of the sweep's step) and its
    ``extra_rpm`` (on the sweep's grid), in order."""
    grid = speed_grid(config, study)
    opts = orbit_studies(config)[study]
    every = max(1, int(round(opts["rpm_step"] / sweep_settings(config, study)["rpm_step"])))
    return np.union1d(grid[::every], np.asarray(opts["extra_rpm"], float))


def orbit_case_dict(config: dict, study: str, root: Path) -> dict:
    """The case of ``study`` whose periodic orbits are shot: its sweep's (:func:`case_dict`), with
    the study's own ``steps_per_revolution`` of the ``orbits`` block where it has one."""
    doc = case_dict(config, all_studies(config)[study], root)
    steps = orbit_studies(config)[study]["steps_per_revolution"]
    if steps is not None:
        doc = deep_merge(doc, {"integration": {"steps_per_revolution": int(steps)}})
    return doc


def case_dict(config: dict, block: dict, root: Path) -> dict:
    """The case mapping of a study block: defaults, support group, the block's own keys."""
    doc = copy.deepcopy(config["defaults"])
    group = block.get("group")
    if group:
        springs = {name: {"kx": k, "ky": k} for name, k in config["support_groups"][group].items()}
        doc = deep_merge(doc, {"supports": {"springs": springs}})
    doc = deep_merge(doc, block.get("case", {}))
    # not resolved: with a root relative to the workflow's directory (the workflow's own), the
    # case holds a relative path, and a study moved or copied whole keeps its parameters
    doc["engine"] = os.path.normpath(str(root / config["engine"]))
    return doc


def map_studies(config: dict) -> dict:
    """The studies a parameter map expands into (``config["maps"]``): one per value and support variant.

    A map ``m`` with ``parameter: {key: rub.k_c, values: [...]}`` and ``variants: {v: {group, case}}``
    gives the studies ``<m>__<v>__<i>`` (``i``: index of the value), each the variant's case with
    the parameter set, on the map's own speed grid; they draw no bifurcation figure.
    """
    out = {}
    for name, spec in (config.get("maps") or {}).items():
        path = spec["parameter"]["key"].split(".")
        for variant, block in spec["variants"].items():
            for i, value in enumerate(spec["parameter"]["values"]):
                over: dict = {}
                node = over
                for k in path[:-1]:
                    node = node.setdefault(k, {})
                node[path[-1]] = value
                out[f"{name}__{variant}__{i}"] = {
                    "description": f"{spec['description']}: {variant}, {spec['parameter']['key']} = {value:g}",
                    "group": block.get("group"),
                    "case": deep_merge(block.get("case", {}), over),
                    "sweep": spec.get("sweep", {}),
                    "figures": {},
                }
    return out


def all_studies(config: dict) -> dict:
    """The config's bifurcation studies and those its parameter maps expand into."""
    return {**config["studies"], **map_studies(config)}


def sweep_settings(config: dict, study: str | None = None) -> dict:
    """The sweep settings of a study: the config's ``sweep``, with the study's own ``sweep`` over them."""
    base = dict(config["sweep"])
    if study is not None:
        base.update(all_studies(config)[study].get("sweep", {}))
    return base


def speed_grid(config: dict, study: str | None = None) -> np.ndarray:
    """Reference-spool speeds (rpm) of a study's sweep, ``rpm_start`` to ``rpm_stop`` by ``rpm_step``."""
    sw = sweep_settings(config, study)
    n = int(round((sw["rpm_stop"] - sw["rpm_start"]) / sw["rpm_step"])) + 1
    return sw["rpm_start"] + sw["rpm_step"] * np.arange(n)


def branches(config: dict, study: str | None = None) -> list:
    d = sweep_settings(config, study).get("direction", "up")
    return ["up", "down"] if d == "both" else [d]


def chunk_ids(config: dict, study: str | None = None) -> list:
    n = len(speed_grid(config, study))
    size = int(sweep_settings(config, study)["chunk_size"])
    return list(range(int(np.ceil(n / size))))


def chunk_speeds(config: dict, branch: str, chunk: int, study: str | None = None) -> np.ndarray:
    grid = speed_grid(config, study)
    if branch == "down":
        grid = grid[::-1]
    size = int(sweep_settings(config, study)["chunk_size"])
    return grid[chunk * size:(chunk + 1) * size]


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
