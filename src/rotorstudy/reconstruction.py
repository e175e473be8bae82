"""The reconstruction search: the values the paper leaves out, chosen against its linear results.

The paper gives no rotor element sizes (Table 1), no strut or mount stiffnesses
and no outer-ring masses. A search file (``config/reconstruction.yaml``) names
*parameters*, each a factor on some of those values of the engine file (the
format of the engine file's ``calibration.factors``: ``keys`` of chosen
``elements`` of ``components``, of ``springs``, of ``point_masses``) with the
bounds of a sensible part, and the search looks for the factors that meet the
engine file's own calibration targets:

- Table 3's natural frequencies (``calibration.targets_hz``), each within
  ``tolerances.frequency``;
- the first critical speeds of the linearised engine at each target node's own
  spool order (``calibration.critical_speeds``,
  :func:`rotorstudy.calibration.critical_speeds`), each within
  ``tolerances.critical_speed``;
- an engine that can be built (:func:`rotorstudy.engine.model.physical_margins`).

Damping is not a parameter: a factor may scale a spring's ``cx``/``cy`` only
together with its ``kx``/``ky`` (its loss factor, a sourced assumption, is then
kept), and a factor on a value the paper gives is refused.

The score of a design is ``sum(error_i / tolerance_i)^2`` over the targets plus
``SHORT_PENALTY`` per millimetre squared by which the design cannot be built; a
design *meets* the targets when every ``|error_i| <= tolerance_i`` and it can be
built. A first critical speed jumps from one resonance peak to another as the
peaks' heights cross the half-of-the-largest rule, so the score is not smooth:
the search is SciPy's differential evolution (seeded, so a rerun finds the same
designs), over the logarithms of the factors. Every evaluated design is kept
(:class:`SearchResult`): the record is what shows how close a buildable engine
comes, and which targets pull against each other.
"""
from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .engine.model import EngineError, apply_factors
from .yamlio import load_yaml

#: score per (mm short of buildable)^2
SHORT_PENALTY = 100.0
#: score per (excess over its tolerance / tolerance)^2 of a frequency used as a constraint
CONSTRAINT_WEIGHT = 100.0
#: score of a design whose evaluation fails (no static equilibrium, say)
FAILED_SCORE = 1e6

#: keys a parameter may scale; damping only together with the matching stiffness
SCALABLE_KEYS = {"od", "id", "length", "kx", "ky", "cx", "cy", "mass"}
DAMPING_NEEDS = {"cx": "kx", "cy": "ky"}


@dataclass(frozen=True)
class SearchOptions:
    """How long and how the differential evolution searches (checked once, here).

    Parameters
    ----------
    generations : int
        Generations of differential evolution (``maxiter``), >= 1.
    population : int
        Designs per generation per parameter (``popsize``), >= 2.
    seed : int
        Seed of the initial population and the mutations.
    workers : int
        Processes that evaluate designs, >= 1.
    mutation, recombination : float
        Differential evolution's (0, 2) and [0, 1] constants.
    frequencies : {"target", "constraint"}
        How Table 3 enters the score: as targets like the critical speeds (each error over its
        tolerance, squared), or as a constraint (nothing inside the tolerance,
        ``CONSTRAINT_WEIGHT`` times the squared excess outside it), so that the search spreads
        over the designs that meet Table 3 and looks there for the critical speeds.
    """

    generations: int = 30
    population: int = 8
    seed: int = 1
    workers: int = 1
    mutation: tuple = (0.5, 1.0)
    recombination: float = 0.7
    frequencies: str = "target"

    def __post_init__(self):
        checks = [("frequencies", self.frequencies in ("target", "constraint"), "target or constraint"),
                  ("generations", self.generations >= 1, ">= 1"), ("population", self.population >= 2, ">= 2"),
                  ("workers", self.workers >= 1, ">= 1"),
                  ("recombination", 0.0 <= self.recombination <= 1.0, "0 <= value <= 1"),
                  ("mutation", all(0.0 < m < 2.0 for m in np.atleast_1d(self.mutation)), "0 < value < 2")]
        for key, ok, allowed in checks:
            if not ok:
                raise ValueError(f"search.{key}: {getattr(self, key)!r}; allowed: {allowed}")


@dataclass(frozen=True)
class Parameter:
    """One factor of the search: what it scales, its bounds, and why it may vary."""

    name: str
    spec: dict  # the calibration-factor format: components/elements/springs/point_masses, keys
    lower: float
    upper: float
    why: str


@dataclass(frozen=True)
class SearchSpace:
    """The parameters of a search file, checked against the engine document they scale."""

    path: str
    engine_path: str
    parameters: tuple
    options: SearchOptions
    source: str = ""

    @property
    def names(self) -> list:
        return [p.name for p in self.parameters]

    @property
    def log_bounds(self) -> list:
        return [(math.log(p.lower), math.log(p.upper)) for p in self.parameters]

    def factors(self, x) -> dict:
        """``name -> factor`` of a point of the search (log factors)."""
        return {p.name: float(math.exp(v)) for p, v in zip(self.parameters, x)}

    def apply(self, doc: dict, factors: dict) -> dict:
        """The engine document with the parameters' values multiplied by ``factors``."""
        specs = {p.name: dict(p.spec, bounds=[p.lower, p.upper]) for p in self.parameters}
        return apply_factors(doc, factors, specs, self.path, "parameters")

    @classmethod
    def from_file(cls, path, engine_path=None) -> "SearchSpace":
        """Read and check a search file (format: ``config/README.md``, "Reconstruction search")."""
        path = Path(path)
        try:
            doc = load_yaml(path.read_bytes())
        except OSError as exc:
            raise EngineError(f"{path}: cannot read the search file: {exc}") from exc
        if not isinstance(doc, dict) or not isinstance(doc.get("parameters"), dict) or not doc["parameters"]:
            raise EngineError(f"{path}: parameters: missing; allowed: a mapping of parameter names to factors")
        engine_path = str(engine_path or doc.get("engine", ""))
        if not engine_path:
            raise EngineError(f"{path}: engine: missing; allowed: the engine file the search scales")
        unknown = set(doc) - {"source", "engine", "search", "parameters"}
        if unknown:
            raise EngineError(f"{path}: {sorted(unknown)[0]}: unknown key; allowed: source, engine, search, parameters")
        given = _paper_values(engine_path)
        params = []
        for name, spec in doc["parameters"].items():
            where = f"{path}: parameters.{name}"
            if not isinstance(spec, dict):
                raise EngineError(f"{where}: expected a mapping (keys, bounds, and what it scales)")
            allowed = {"components", "elements", "springs", "point_masses", "keys", "bounds", "why"}
            bad = set(spec) - allowed
            if bad:
                raise EngineError(f"{where}.{sorted(bad)[0]}: unknown key; allowed: {', '.join(sorted(allowed))}")
            keys = list(spec.get("keys") or [])
            if not keys or not set(keys) <= SCALABLE_KEYS:
                raise EngineError(f"{where}.keys: {keys!r}; allowed: a list of {', '.join(sorted(SCALABLE_KEYS))}")
            for damping, stiffness in DAMPING_NEEDS.items():
                if damping in keys and stiffness not in keys:
                    raise EngineError(f"{where}.keys: {damping} without {stiffness}: damping is not a search "
                                      f"parameter; allowed: {damping} only with {stiffness} (a kept loss factor)")
            bounds = spec.get("bounds")
            if (not isinstance(bounds, list) or len(bounds) != 2
                    or not all(isinstance(b, (int, float)) and b > 0 for b in bounds) or not bounds[0] < bounds[1]):
                raise EngineError(f"{where}.bounds: {bounds!r}; allowed: [lower, upper] with 0 < lower < upper")
            if not spec.get("why"):
                raise EngineError(f"{where}.why: missing; allowed: a sentence saying why this value may vary")
            for section in ("springs", "point_masses", "components"):
                for entry in spec.get(section, []):
                    if entry in given.get(section, set()):
                        raise EngineError(f"{where}.{section}: {entry!r} has values from the paper; allowed: "
                                          "values the engine file marks as reconstructed or assumed")
            params.append(Parameter(name, {k: v for k, v in spec.items() if k not in ("bounds", "why")},
                                    float(bounds[0]), float(bounds[1]), str(spec["why"])))
        try:
            options = SearchOptions(**(doc.get("search") or {}))
        except (TypeError, ValueError) as exc:
            raise EngineError(f"{path}: {exc}") from exc
        return cls(str(path), engine_path, tuple(params), options, str(doc.get("source", "")))


def _paper_values(engine_path) -> dict:
    """``section -> names`` of the engine file's springs, point masses and components (by their
    elements) whose source is the paper."""
    doc = load_yaml(Path(engine_path).read_bytes())
    out = {"components": {c["name"] for c in doc.get("components", [])
                          if any(str(e.get("source", "")).startswith("paper") for e in c.get("elements", []))}}
    for section in ("springs", "point_masses"):
        names = set()
        for entry in doc.get(section, []) or []:
            src = entry.get("source", "")
            text = src.get("*", "") if isinstance(src, dict) else str(src)
            if text.startswith("paper"):
                names.add(entry.get("name"))
        out[section] = names
    return out


@dataclass
class Design:
    """One evaluated design: its factors, what it gives, and its score."""

    factors: dict
    frequencies_hz: np.ndarray
    critical_rpm: np.ndarray
    short_mm: float  # how far from buildable (0: it can be built)
    score: float
    meets: bool


@dataclass
class SearchResult:
    """Every design the search evaluated, in order, and the best."""

    space: SearchSpace
    targets_hz: np.ndarray
    critical_targets_rpm: np.ndarray
    tolerances: tuple  # (frequency, critical speed), relative
    designs: list = field(default_factory=list)
    seconds: float = 0.0

    @property
    def best(self) -> Design:
        return min(self.designs, key=lambda d: d.score)

    @classmethod
    def from_dataset(cls, ds, space: SearchSpace) -> "SearchResult":
        """The record of :func:`search_dataset` read back (for its analysis without a new search)."""
        stored = [str(p) for p in ds["parameter"].values]
        if stored != space.names:
            raise EngineError(f"{space.path}: parameters: the record has {stored}; "
                              f"allowed: the search file's {space.names}")
        res = cls(space, ds["target_frequency"].values, ds["target_critical_speed"].values,
                  (float(ds.attrs["frequency_tolerance"]), float(ds.attrs["critical_speed_tolerance"])),
                  seconds=float(ds.attrs.get("seconds", 0.0)))
        for i in range(ds.sizes["design"]):
            res.designs.append(Design(dict(zip(space.names, map(float, ds["factor"].values[i]))),
                                      ds["frequency"].values[i], ds["critical_speed"].values[i],
                                      float(ds["short_of_buildable"].values[i]), float(ds["score"].values[i]),
                                      bool(ds["meets"].values[i])))
        return res

    def errors_percent(self, d: Design) -> np.ndarray:
        return np.concatenate([100 * (d.frequencies_hz / self.targets_hz - 1),
                               100 * (d.critical_rpm / self.critical_targets_rpm - 1)])


def targets_of(engine_doc: dict, filename: str) -> tuple:
    """``(targets_hz, critical targets, tolerances)`` of an engine document's calibration block."""
    from .calibration import critical_targets

    cal = engine_doc.get("calibration") or {}
    if not cal.get("targets_hz"):
        raise EngineError(f"{filename}: calibration.targets_hz: missing; nothing to search against")
    crit, _, _ = critical_targets(cal)
    tol = cal.get("tolerances", {})
    return (np.asarray(cal["targets_hz"], float), np.array([t.spool_rpm for t in crit]),
            (float(tol.get("frequency", 0.01)), float(tol.get("critical_speed", 0.03))))


def score_design(errors_f, errors_c, short_mm: float, tolerances, frequencies: str = "target") -> tuple:
    """``(score, meets)`` of a design's relative errors (frequencies, critical speeds) and its
    shortfall from buildable (mm); ``frequencies`` as in :class:`SearchOptions`."""
    tf, tc = tolerances
    ef, ec = np.asarray(errors_f) / tf, np.asarray(errors_c) / tc
    if frequencies == "constraint":
        excess = np.maximum(np.abs(ef) - 1.0, 0.0)
        f_part = CONSTRAINT_WEIGHT * float(np.sum(excess * excess))
    else:
        f_part = float(np.sum(ef * ef))
    score = f_part + float(np.sum(ec * ec)) + SHORT_PENALTY * short_mm ** 2
    return score, bool(np.all(np.abs(ef) <= 1.0) and np.all(np.abs(ec) <= 1.0) and short_mm <= 0.0)


def evaluate_design(space: SearchSpace, engine_doc: dict, factors: dict) -> Design:
    """Build the design and measure it (:func:`rotorstudy.calibration.evaluate`)."""
    from .calibration import evaluate

    tf, tc_rpm, tol = targets_of(engine_doc, space.engine_path)
    try:
        freqs, crit, margins = evaluate(space.apply(engine_doc, factors), space.engine_path)
    except Exception:  # noqa: BLE001 -- a design that cannot be analysed is a bad design, not a crash
        nan = np.full(len(tf), np.nan)
        return Design(factors, nan, np.full(len(tc_rpm), np.nan), np.nan, FAILED_SCORE, False)
    short = 1e3 * math.sqrt(sum(max(0.0, -m.margin) ** 2 for m in margins))
    score, meets = score_design(freqs / tf - 1, crit / tc_rpm - 1 if len(tc_rpm) else [], short, tol,
                                space.options.frequencies)
    return Design(factors, freqs, crit, short, score, meets)


class _Evaluations:
    """The map differential evolution calls for each generation: it evaluates the designs (in
    worker processes when there are several), keeps every one, and returns their scores."""

    def __init__(self, space: SearchSpace, engine_doc: dict, result: SearchResult, pool, progress):
        self.space, self.doc, self.result, self.pool, self.progress = space, engine_doc, result, pool, progress

    def __call__(self, _objective, points):
        jobs = [(self.space, self.doc, self.space.factors(x)) for x in points]
        designs = self.pool.starmap(evaluate_design, jobs) if self.pool else [evaluate_design(*j) for j in jobs]
        self.result.designs.extend(designs)
        if self.progress:
            best = self.result.best
            self.progress(f"{len(self.result.designs)} designs, best score {best.score:.3g}"
                          f" ({'meets' if best.meets else 'misses'} the targets)")
        return [d.score for d in designs]


def search(space: SearchSpace, progress=None) -> SearchResult:
    """Differential evolution over the space's log factors, from a seeded Latin hypercube with the
    engine file as it is (all factors 1) as one member: the search can only improve on it."""
    from multiprocessing import get_context

    from scipy.optimize import differential_evolution

    engine_doc = load_yaml(Path(space.engine_path).read_bytes())
    tf, tc, tol = targets_of(engine_doc, space.engine_path)
    result = SearchResult(space, tf, tc, tol)
    o = space.options
    start = time.perf_counter()
    pool = get_context("spawn").Pool(o.workers) if o.workers > 1 else None
    try:
        differential_evolution(lambda x: 0.0, space.log_bounds, maxiter=o.generations, popsize=o.population,
                               mutation=o.mutation, recombination=o.recombination, seed=o.seed, polish=False,
                               tol=0.0, init="latinhypercube", updating="deferred",
                               x0=np.zeros(len(space.parameters)),  # the engine file as it is: one member
                               workers=_Evaluations(space, engine_doc, result, pool, progress))
    finally:
        if pool:
            pool.close()
            pool.join()
    result.seconds = time.perf_counter() - start
    return result


def search_dataset(result: SearchResult, provenance: dict):
    """Every evaluated design as an xarray Dataset (dimension ``design``), with units."""
    import xarray as xr

    names = result.space.names
    d = result.designs
    nf, nc = len(result.targets_hz), len(result.critical_targets_rpm)
    ds = xr.Dataset(
        {"factor": (("design", "parameter"), np.array([[x.factors[n] for n in names] for x in d]),
                    {"units": "1", "long_name": "factor on the engine file's values"}),
         "frequency": (("design", "mode"), np.array([x.frequencies_hz for x in d]).reshape(len(d), nf),
                       {"units": "Hz", "long_name": "natural frequency of the Table 3 configuration"}),
         "critical_speed": (("design", "target"), np.array([x.critical_rpm for x in d]).reshape(len(d), nc),
                            {"units": "rpm", "long_name": "first critical speed of the linearised engine, "
                                                          "at the target's own spool order"}),
         "short_of_buildable": ("design", np.array([x.short_mm for x in d]),
                                {"units": "mm", "long_name": "root-sum-square of the physical margins' shortfalls"}),
         "score": ("design", np.array([x.score for x in d]), {"units": "1"}),
         "meets": ("design", np.array([x.meets for x in d], dtype=np.int8),
                   {"units": "1", "long_name": "every target within its tolerance and buildable",
                    "flag_values": "0 1", "flag_meanings": "misses meets"})},
        coords={"parameter": names, "mode": np.arange(1, nf + 1), "target": np.arange(nc),
                "target_frequency": ("mode", result.targets_hz, {"units": "Hz"}),
                "target_critical_speed": ("target", result.critical_targets_rpm, {"units": "rpm"}),
                "lower_bound": ("parameter", [p.lower for p in result.space.parameters], {"units": "1"}),
                "upper_bound": ("parameter", [p.upper for p in result.space.parameters], {"units": "1"})})
    ds.attrs.update(provenance)
    ds.attrs.update(title="reconstruction search: every evaluated design", search_file=result.space.path,
                    engine_file=result.space.engine_path, seconds=round(result.seconds, 1),
                    frequency_tolerance=result.tolerances[0], critical_speed_tolerance=result.tolerances[1])
    return ds


def within_table3(result: SearchResult) -> list:
    """``(index, design)`` of the recorded designs that can be built and meet every frequency
    target, best score first."""
    tol = result.tolerances[0]
    keep = [(i, d) for i, d in enumerate(result.designs) if d.short_mm == 0.0
            and np.all(np.abs(d.frequencies_hz / result.targets_hz - 1) <= tol)]
    return sorted(keep, key=lambda p: p[1].score)


def critical_mode_record(result: SearchResult, designs: list) -> list:
    """What each critical speed of ``designs`` (``(index, design)`` pairs of the record) is: per design and target,
    the frequency of the mode that contributes most to the node's response to its spool's
    unbalance at the critical speed (:func:`rotorstudy.modal_energy.driven_mode`), that mode's
    largest strain shares, and the share held by the springs to ground (the mounts).

    Returns rows (dicts) for a CSV.
    """
    from .calibration import critical_targets
    from .engine.model import build_engine
    from .modal_energy import excited_critical_modes, ground_spring_share, strain_summary

    doc = load_yaml(Path(result.space.engine_path).read_bytes())
    targets, keys, _ = critical_targets(doc["calibration"])
    rows = []
    for i, d in designs:
        design_doc = result.space.apply(doc, d.factors)
        engine = build_engine(design_doc, result.space.engine_path, check_physical=False)
        found = excited_critical_modes(engine, keys, result.space.engine_path,
                                       [(t.node, t.spool, c) for t, c in zip(targets, d.critical_rpm)], [t.node for t in targets])
        errors = result.errors_percent(d)
        for j, (t, (_, _, _, m)) in enumerate(zip(targets, found)):
            rows.append(dict(design=i, score=round(d.score, 3), target=j, node=t.node, spool=t.spool,
                             critical_rpm=round(float(d.critical_rpm[j]), 1),
                             critical_error_percent=round(float(errors[len(result.targets_hz) + j]), 2),
                             table3_max_error_percent=round(float(np.max(np.abs(errors[:len(result.targets_hz)]))), 3),
                             mode_frequency_hz=round(m["frequency_hz"], 2),
                             mount_strain_share=round(ground_spring_share(m, engine), 4),
                             largest_strain_shares=strain_summary(m, 3)))
    return rows


# -- writing the chosen design into the engine file ------------------------------------------------

_NUMBER = r"[-+0-9.eE]+"


def _scale_in_line(line: str, keys, factor: float, where: str) -> str:
    for k in keys:
        pattern = re.compile(rf"(\b{k}:\s*)({_NUMBER})")
        line, n = pattern.subn(lambda m: f"{m.group(1)}{float(m.group(2)) * factor:.4g}", line, count=1)
        if n == 0 and k in ("od", "length", "kx", "mass"):
            raise EngineError(f"{where}: no '{k}: <number>' on its line; write the entry as one flow mapping")
    return line


def write_design(engine_path, space: SearchSpace, factors: dict) -> None:
    """Multiply the engine file's values by a design's factors in its text, keeping its layout.

    Each scaled entry must be one flow-mapping line (``- {length: ..., od: ...}``, ``- {name:
    strut, ...}``), as the project's engine files are; the new text is checked to give the same
    document as the factors applied to the old one (to the 4 digits written)."""
    path = Path(engine_path)
    text = path.read_text()
    before = load_yaml(text.encode())
    lines = text.split("\n")
    named = {}  # entry name -> line index
    for i, line in enumerate(lines):
        m = re.match(r"\s*-\s*\{[^}]*?\bname:\s*([A-Za-z0-9_]+)", line)
        if m:
            named.setdefault(m.group(1), i)
    elements = {}  # component name -> line indices of its elements
    current = None
    for i, line in enumerate(lines):
        m = re.match(r"\s*-\s*name:\s*([A-Za-z0-9_]+)\s*$", line)
        if m:
            current = m.group(1)
        elif current and re.match(r"\s*-\s*\{\s*length:", line):
            elements.setdefault(current, []).append(i)
    for p in space.parameters:
        f = factors[p.name]
        if f == 1.0:
            continue
        for cname in p.spec.get("components", []):
            rows = elements.get(cname, [])
            for ei in p.spec.get("elements", range(len(rows))):
                if ei >= len(rows):
                    raise EngineError(f"{path}: components.{cname}.elements[{ei}]: not a one-line element entry")
                lines[rows[ei]] = _scale_in_line(lines[rows[ei]], p.spec["keys"], f,
                                                 f"{path}: components.{cname}.elements[{ei}]")
        for section in ("springs", "point_masses"):
            for name in p.spec.get(section, []):
                if name not in named:
                    raise EngineError(f"{path}: {section}.{name}: not a one-line '- {{name: ...}}' entry")
                lines[named[name]] = _scale_in_line(lines[named[name]], p.spec["keys"], f,
                                                    f"{path}: {section}.{name}")
    new = "\n".join(lines)
    expect = space.apply(before, factors)
    got = load_yaml(new.encode())
    if not _same(expect, got, rtol=1e-3):
        raise EngineError(f"{path}: the rewritten file does not give the design's values; nothing written")
    path.write_text(new)


def _same(a, b, rtol: float) -> bool:
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k], rtol) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_same(x, y, rtol) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(float(a), float(b), rel_tol=rtol)
    return a == b
