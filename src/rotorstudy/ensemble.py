"""The ensemble: plausible reconstructions of the paper's engine, each a study's engine.

The paper leaves out the rotors' sections, the struts, the mounts, the ring masses and every
damping value; the reconstruction search (:mod:`rotorstudy.reconstruction`) records thousands of
designs, hundreds of them buildable and within Table 3. An ensemble member is one of those
designs, chosen by the linear criteria alone (buildable, every Table 3 frequency within the
ensemble's tolerance), with its damping drawn within the ranges its sources give (the loss
factors and the Rayleigh damping the engine file cites; never fitted). Members are chosen for
spread: a seeded Latin hypercube (SciPy's ``qmc``) over the search's factors (log scale, within
their bounds) and the damping ranges, each of its points taken by the nearest design not yet
taken. The member list with each member's provenance is the ensemble file
(``config/ensemble.yaml``), so the ensemble never reruns the search; :func:`write_member_engine`
turns a member into its engine file (``rotorstudy reconstruct --member NAME --write``).
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .engine.model import EngineError
from .reconstruction import SearchResult, SearchSpace, _same, write_design
from .yamlio import load_yaml


@dataclass(frozen=True)
class DampingRange:
    """A damping value drawn per member: a factor on the engine file's damping, within the range
    its source gives.

    Parameters
    ----------
    name : str
        What it is (``strut_loss_factor``, ``mount_loss_factor``, ``rayleigh``).
    lower, upper : float
        The range of the physical value (a loss factor, or a factor on the Rayleigh constants).
    file_value : float
        The engine file's value of the same quantity: a member's damping is the file's times
        ``value / file_value``.
    springs : tuple
        Springs whose ``cx``/``cy`` it scales (a loss factor: c = eta k / omega0).
    components : tuple
        Components whose Rayleigh ``alpha``/``beta`` it scales (``"*"``: every component).
    source : str
        Where the range comes from.
    """

    name: str
    lower: float
    upper: float
    file_value: float
    springs: tuple = ()
    components: tuple = ()
    source: str = ""


@dataclass(frozen=True)
class Member:
    """One member: its design in the search record, its factors, its damping, its linear errors."""

    name: str
    design: int
    factors: dict
    damping: dict
    table3_errors_percent: tuple
    critical_errors_percent: tuple
    calibration: dict = field(default_factory=dict)  # the engine file's calibration factor values, refit


@dataclass(frozen=True)
class EnsembleFile:
    """The ensemble file (``config/ensemble.yaml``), checked once."""

    path: str
    search_file: str
    record: str
    search_seed: int
    tolerance: float
    selection_seed: int
    damping: tuple
    members: tuple
    source: str = ""
    root: str = "."
    morris: dict = field(default_factory=dict)  # the Morris design the members are the points of, if any

    def member(self, name: str) -> Member:
        for m in self.members:
            if m.name == name:
                return m
        raise EngineError(f"{self.path}: members: no member {name!r}; allowed: "
                          f"{', '.join(m.name for m in self.members)}")

    def search_space(self) -> SearchSpace:
        """The search file the members' factors belong to, its engine file resolved against the
        same project root as the search file."""
        search = Path(self.search_file)
        engine = Path(self.root) / load_yaml(search.read_bytes())["engine"]
        return SearchSpace.from_file(search, engine_path=str(engine))

    @classmethod
    def from_file(cls, path, members_needed: bool = True, root=".") -> "EnsembleFile":
        """Read and check an ensemble file; ``members_needed=False`` reads one whose members are
        still to be chosen (its damping ranges, tolerance and seed). ``root``: the project root its
        paths (the search file, and the search file's engine) are relative to."""
        path = Path(path)
        try:
            doc = load_yaml(path.read_bytes()) or {}
        except OSError as exc:
            raise EngineError(f"{path}: cannot read the ensemble file: {exc}") from exc
        allowed = {"source", "search_file", "record", "search_seed", "tolerance", "selection_seed", "damping",
                   "members", "spread", "morris"}
        bad = sorted(set(doc) - allowed)
        if bad:
            raise EngineError(f"{path}: {bad[0]}: unknown key; allowed: {', '.join(sorted(allowed))}")
        for key in ("search_file", "tolerance", "damping", "members", "selection_seed"):
            if key not in doc:
                raise EngineError(f"{path}: {key}: missing")
        tol = float(doc["tolerance"])
        if not 0 < tol < 0.2:
            raise EngineError(f"{path}: tolerance: {tol!r}; allowed: 0 < value < 0.2 (a relative error)")
        damping = tuple(_damping_range(name, spec, f"{path}: damping.{name}") for name, spec in doc["damping"].items())
        search_file = str(Path(root) / doc["search_file"])
        if not Path(search_file).is_file():
            raise EngineError(f"{path}: search_file: {doc['search_file']!r} is not a file (relative to {root})")
        space = cls(str(path), search_file, "", -1, tol, -1, (), (), "", str(root)).search_space()
        members, seen = [], set()
        for i, m in enumerate(doc["members"] or []):
            where = f"{path}: members[{i}]"
            if m.get("name") in seen:
                raise EngineError(f"{where}.name: {m.get('name')!r} appears twice")
            seen.add(m.get("name"))
            if set(m.get("factors", {})) != set(space.names):
                raise EngineError(f"{where}.factors: {sorted(m.get('factors', {}))}; allowed: the search file's "
                                  f"{space.names}")
            for p in space.parameters:
                f = float(m["factors"][p.name])
                if not p.lower <= f <= p.upper:
                    raise EngineError(f"{where}.factors.{p.name}: {f!r}; allowed: {p.lower} to {p.upper}")
            for d in damping:
                v = float(m.get("damping", {}).get(d.name, float("nan")))
                if not d.lower <= v <= d.upper:
                    raise EngineError(f"{where}.damping.{d.name}: {v!r}; allowed: {d.lower} to {d.upper} ({d.source})")
            members.append(Member(str(m["name"]), int(m.get("design", -1)), {k: float(v) for k, v in m["factors"].items()},
                                  {k: float(v) for k, v in m["damping"].items()},
                                  tuple(float(e) for e in m.get("table3_errors_percent", [])),
                                  tuple(float(e) for e in m.get("critical_errors_percent", [])),
                                  {k: float(v) for k, v in (m.get("calibration") or {}).items()}))
        if not members and members_needed:
            raise EngineError(f"{path}: members: none; allowed: a list of members")
        morris = dict(doc.get("morris") or {})
        if morris and set(morris) != {"trajectories", "levels", "seed", "bounds"}:
            raise EngineError(f"{path}: morris: {sorted(morris)}; allowed: trajectories, levels, seed, bounds")
        return cls(str(path), search_file, str(doc.get("record", "")), int(doc.get("search_seed", -1)), tol,
                   int(doc["selection_seed"]), damping, tuple(members), str(doc.get("source", "")), str(root), morris)


def _damping_range(name: str, spec: dict, where: str) -> DampingRange:
    lo, hi = (float(x) for x in spec["range"])
    fv = float(spec["file_value"])
    if not 0 < lo <= fv <= hi:
        raise EngineError(f"{where}: range {spec['range']!r} and file_value {fv!r}; allowed: 0 < lower <= "
                          "file_value <= upper (the file's own value inside its source's range)")
    if not spec.get("source"):
        raise EngineError(f"{where}.source: missing; allowed: where the range comes from")
    if bool(spec.get("springs")) == bool(spec.get("components")):
        raise EngineError(f"{where}: give either springs (a loss factor) or components (Rayleigh constants)")
    return DampingRange(name, lo, hi, fv, tuple(spec.get("springs") or ()), tuple(spec.get("components") or ()),
                        str(spec["source"]))


# -- choosing the members --------------------------------------------------------------------------

def candidates(result: SearchResult, tolerance: float) -> list:
    """``(index, design)`` of the record's designs that can be built and meet every Table 3
    frequency within ``tolerance`` (relative): the only designs a member may be."""
    keep = []
    for i, d in enumerate(result.designs):
        if d.short_mm == 0.0 and np.all(np.isfinite(d.frequencies_hz)) \
                and np.all(np.abs(d.frequencies_hz / result.targets_hz - 1) <= tolerance):
            keep.append((i, d))
    return keep


def unit_coordinates(space: SearchSpace, factors: dict) -> np.ndarray:
    """A design's factors in the unit cube of the search's log bounds."""
    return np.array([(math.log(factors[p.name]) - math.log(p.lower)) / (math.log(p.upper) - math.log(p.lower))
                     for p in space.parameters])


def choose_members(result: SearchResult, n: int, seed: int, tolerance: float, damping: tuple) -> tuple:
    """``(members, spread)``: ``n`` members spread over the candidates' factors, with damping.

    A Latin hypercube of ``n`` points (seeded; its dimensions the search's factors and the
    damping ranges) is drawn; each point in turn takes the nearest candidate design not yet taken
    (Euclidean distance in the unit cube of the log factors), and its damping coordinates give the
    member's damping (uniform within each range). ``spread`` compares the members' centred L2
    discrepancy in the factor cube with that of the ``n`` best-scoring candidates (lower is more
    evenly spread).
    """
    from scipy.stats import qmc

    pool = candidates(result, tolerance)
    if len(pool) < n:
        raise EngineError(f"{result.space.path}: {len(pool)} buildable designs within {100 * tolerance:g} % of "
                          f"Table 3 in the record; allowed: at least the {n} members asked for")
    space = result.space
    coords = np.array([unit_coordinates(space, d.factors) for _, d in pool])
    points = qmc.LatinHypercube(d=len(space.parameters) + len(damping), seed=seed).random(n)
    taken, members = set(), []
    for k, pt in enumerate(points):
        dist = np.linalg.norm(coords - pt[:len(space.parameters)], axis=1)
        dist[list(taken)] = np.inf
        j = int(np.argmin(dist))
        taken.add(j)
        i, d = pool[j]
        errs = result.errors_percent(d)
        nf = len(result.targets_hz)
        members.append(Member(f"m{k + 1}", int(i), dict(d.factors),
                              {r.name: float(r.lower + u * (r.upper - r.lower))
                               for r, u in zip(damping, pt[len(space.parameters):])},
                              tuple(float(e) for e in errs[:nf]), tuple(float(e) for e in errs[nf:])))
    chosen = coords[sorted(taken)]
    best = coords[np.argsort([d.score for _, d in pool])[:n]]
    spread = dict(candidates=len(pool), members_discrepancy=float(qmc.discrepancy(np.clip(chosen, 0, 1))),
                  best_scoring_discrepancy=float(qmc.discrepancy(np.clip(best, 0, 1))))
    return members, spread


def ensemble_text(members: list, spread: dict, damping: tuple, search_file: str, record: str, search_seed: int,
                  tolerance: float, seed: int, source: str, morris: dict | None = None) -> str:
    """The ensemble file's text (YAML): its choice, its damping ranges and its members."""
    lines = ["# The ensemble: buildable engines within Table 3, chosen for spread over the reconstructed factors",
             "# (rotorstudy.ensemble.choose_members; written by `rotorstudy reconstruct --analyse RECORD --choose N`).",
             "# Members are chosen by linear criteria only; their damping is drawn within each range's source.",
             f"source: {_q(source)}", f"search_file: {search_file}", f"record: {record}",
             f"search_seed: {search_seed}", f"tolerance: {tolerance:g}", f"selection_seed: {seed}",
             "spread: {" + ", ".join(f"{k}: {v:.6g}" for k, v in spread.items()) + "}"]
    if morris:
        lines.append(f"morris: {{trajectories: {morris['trajectories']}, levels: {morris['levels']}, "
                     f"seed: {morris['seed']}, bounds: {{"
                     + ", ".join(f"{k}: [{lo:.9g}, {hi:.9g}]" for k, (lo, hi) in morris["bounds"].items()) + "}}")
    lines.append("damping:")
    for r in damping:
        what = f"springs: {json.dumps(list(r.springs))}" if r.springs else f"components: {json.dumps(list(r.components))}"
        lines.append(f"  {r.name}: {{range: [{r.lower:g}, {r.upper:g}], file_value: {r.file_value:g}, {what},")
        lines.append(f"    source: {_q(r.source)}}}")
    lines.append("members:")
    for m in members:
        lines.append(f"  - name: {m.name}")
        lines.append(f"    design: {m.design}")
        lines.append("    factors: {" + ", ".join(f"{k}: {v:.9g}" for k, v in m.factors.items()) + "}")
        lines.append("    damping: {" + ", ".join(f"{k}: {v:.4g}" for k, v in m.damping.items()) + "}")
        lines.append("    table3_errors_percent: [" + ", ".join(f"{e:.3f}" for e in m.table3_errors_percent) + "]")
        lines.append("    critical_errors_percent: [" + ", ".join(f"{e:.2f}" for e in m.critical_errors_percent) + "]")
        if m.calibration:
            lines.append("    calibration: {" + ", ".join(f"{k}: {v:.9g}" for k, v in m.calibration.items()) + "}")
    return "\n".join(lines) + "\n"


def _q(text: str) -> str:
    return '"' + str(text).replace('"', "'") + '"'


# -- a member's engine file ------------------------------------------------------------------------

_NUMBER = r"[-+0-9.eE]+"


def _scale(line: str, keys, factor: float, where: str) -> str:
    for k in keys:
        line, n = re.subn(rf"(\b{k}:\s*)({_NUMBER})", lambda m: f"{m.group(1)}{float(m.group(2)) * factor:.4g}",
                          line, count=1)
        if n == 0:
            raise EngineError(f"{where}: no '{k}: <number>' on its line")
    return line


def _apply_damping(doc: dict, damping: tuple, values: dict) -> dict:
    """The engine document with each damping range's values scaled (the check of the text edit)."""
    import copy

    doc = copy.deepcopy(doc)
    for r in damping:
        f = values[r.name] / r.file_value
        for s in doc.get("springs", []):
            if s["name"] in r.springs:
                for k in ("cx", "cy"):
                    s[k] = s[k] * f
        for c in doc.get("components", []):
            if ("*" in r.components or c["name"] in r.components) and "rayleigh" in c:
                for k in ("alpha", "beta"):
                    c["rayleigh"][k] = c["rayleigh"][k] * f
    return doc


def write_member_engine(ensemble: EnsembleFile, name: str, out_path) -> Path:
    """Write member ``name``'s engine file: the search's engine file with the member's design
    factors (:func:`rotorstudy.reconstruction.write_design`) and damping applied in its text,
    under a header naming the member's provenance; checked to give the values it should."""
    m = ensemble.member(name)
    space = ensemble.search_space()
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(Path(space.engine_path).read_text())
    write_design(tmp, space, m.factors)
    if m.calibration:  # a Morris point's own refit of the engine file's calibration factors
        from .calibration import write_factors

        write_factors(tmp, m.calibration)
    designed = load_yaml(tmp.read_bytes())
    lines = tmp.read_text().split("\n")
    component = None
    for i, line in enumerate(lines):
        head = re.match(r"\s*-\s*name:\s*([A-Za-z0-9_]+)\s*$", line)
        if head:
            component = head.group(1)
        for r in ensemble.damping:
            f = m.damping[r.name] / r.file_value
            spring = re.match(r"\s*-\s*\{\s*name:\s*([A-Za-z0-9_]+)", line)
            if spring and spring.group(1) in r.springs:
                lines[i] = _scale(lines[i], ("cx", "cy"), f, f"{space.engine_path}: springs.{spring.group(1)}")
            if component and re.match(r"\s*rayleigh:\s*\{", line) and ("*" in r.components or component in r.components):
                lines[i] = _scale(lines[i], ("alpha", "beta"), f, f"{space.engine_path}: {component}.rayleigh")
    header = [f"# ensemble member {m.name} of {ensemble.path}: design {m.design} of the search record "
              f"{ensemble.record or '(not kept)'} (search seed {ensemble.search_seed}), written by rotorstudy.ensemble",
              "# factors: " + ", ".join(f"{k} {v:.4g}" for k, v in m.factors.items()),
              "# damping: " + ", ".join(f"{k} {v:.4g}" for k, v in m.damping.items()),
              "# Table 3 errors (%): " + ", ".join(f"{e:+.2f}" for e in m.table3_errors_percent)
              + "; critical speed errors (%): " + ", ".join(f"{e:+.1f}" for e in m.critical_errors_percent)]
    text = "\n".join(header + lines)
    if not _same(_apply_damping(designed, ensemble.damping, m.damping), load_yaml(text.encode()), rtol=1e-3):
        tmp.unlink()
        raise EngineError(f"{out}: the member's engine file does not give its damping values; nothing written")
    tmp.write_text(text)
    tmp.replace(out)
    return out


# -- a Morris design as members ----------------------------------------------------------------------

def morris_members(ensemble: EnsembleFile, options, workdir, progress=None, bounds: str = "members") -> tuple:
    """``(members, factors, design, failures)``: the points of a Morris design as members.

    The screened factors are the search's parameters but those the engine file's calibration
    refits (``calibration.factors``: their value is what brings Table 3 back) and the damping
    ranges (:func:`rotorstudy.sensitivity.search_factors`). ``bounds``: ``"members"`` screens each
    search factor over the range the ensemble file's members span (the plausible reconstructions:
    over the search's whole bounds most points miss Table 3 even after the refit, measured: 6 of 8
    points of a two-factor design over the rings' 0.5-3 and the overhang's 0.5-2), ``"search"``
    over the search file's bounds. Each point's engine is refit to Table 3
    by the calibration factors (:func:`rotorstudy.calibration.calibrate`, from the file's values),
    so that every member meets Table 3 as the ensemble's do; ``failures`` names the points that
    still miss Table 3 by more than the ensemble's tolerance or cannot be built (a screening needs
    every point: narrow the bounds, or drop the factor, and draw again). ``workdir``: where the
    points' engine files are written while they are refit.
    """
    import dataclasses

    from .calibration import calibrate
    from .sensitivity import design, search_factors, values

    space = ensemble.search_space()
    cal_names = set((load_yaml(Path(space.engine_path).read_bytes()).get("calibration") or {}).get("factors") or {})
    kept = [p for p in space.parameters if p.name not in cal_names]
    if bounds == "members":
        spans = {p.name: [m.factors[p.name] for m in ensemble.members] for p in kept}
        flat = [n for n, v in spans.items() if not v or min(v) == max(v)]
        if flat:
            raise EngineError(f"{ensemble.path}: members: {len(ensemble.members)} members do not span {flat}; "
                              "allowed: members that differ in every screened factor (or bounds='search')")
        kept = [dataclasses.replace(p, lower=min(spans[p.name]), upper=max(spans[p.name])) for p in kept]
    elif bounds != "search":
        raise EngineError(f"morris bounds: {bounds!r}; allowed: members, search")
    factors = search_factors(dataclasses.replace(space, parameters=tuple(kept)), ensemble.damping)
    x = design(factors, options)
    members, failures = [], []
    for k, row in enumerate(x):
        v = values(factors, row)
        member = Member(f"p{k + 1}", -1, {p.name: v.get(p.name, 1.0) for p in space.parameters},
                        {r.name: v[r.name] for r in ensemble.damping}, (), ())
        probe = dataclasses.replace(ensemble, members=(member,))
        path = write_member_engine(probe, member.name, Path(workdir) / f"{member.name}.yaml")
        fit = calibrate(path)
        errs = fit.errors_percent
        nf = len(fit.targets_hz)
        short = any(mg.margin < 0 for mg in fit.margins)
        if short or np.any(np.abs(errs[:nf]) > 100 * ensemble.tolerance):
            failures.append(f"{member.name}: " + ("cannot be built" if short else
                                                  f"Table 3 errors {np.round(errs[:nf], 2).tolist()} %"))
        members.append(dataclasses.replace(member, calibration=fit.factors,
                                           table3_errors_percent=tuple(float(e) for e in errs[:nf]),
                                           critical_errors_percent=tuple(float(e) for e in errs[nf:])))
        if progress:
            progress(f"{k + 1} of {len(x)} points refit to Table 3")
    return members, factors, x, failures
