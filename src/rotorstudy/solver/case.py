"""A case: an engine and its operating conditions, read from YAML and validated.

A case file names the engine file (relative to the case file) and says how to
run it; every key is optional except ``engine``::

    engine: engine.yaml
    name: no-rub Group1 1um
    speed_ratio: 1.5            # omega1/omega2; default: the engine's spools
    supports:
      variant: nonlinear        # or linear (bearings as springs, no SFD; Sec 3, 4.2.1)
      springs: {cage1: {kx: 5.0e7, ky: 5.0e7}}
      sfds: [sfd2, sfd3, sfd4, sfd6]   # active dampers (default: all of the engine)
    bearing_clearance: 1.0e-6   # overrides every bearing
    sfd: {clearance: 1.0e-4, mu: 1.14e-2}   # overrides every active SFD
    rub: {enabled: false, k_c: 1.0e9}       # rub on/off and overrides of every rub
    unbalance: [{node: 5, value: 1.0e-5, phase_deg: 0}, {node: 14, value: 2.0e-5}]
    integration: {steps_per_revolution: 256, settle_tolerance: 0.005, max_transient_revolutions: 400}
    record_nodes: [5, 14]
    reduction: {max_frequency: 5000.0}      # component modes up to 5 kHz (omit: the full model)
"""
from __future__ import annotations

import copy
import hashlib
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import yaml

from ..engine.model import EngineError
from ..yamlio import load_yaml, validate_against_schema, yaml_error

@dataclass(frozen=True)
class IntegrationOptions:
    """How an operating point is integrated and when it counts as steady (the case's
    ``integration`` block), typed and checked once; change one by :func:`dataclasses.replace`.

    Parameters
    ----------
    steps_per_revolution : int
        Time steps per revolution of the reference spool; ``dt = T_ref / steps_per_revolution``,
        at most ``max_time_step``.
    scheme : str
        The time scheme, a name of :data:`rotorstudy.solver.schemes.SCHEMES`:
        ``generalized_alpha`` (default) or ``hht_alpha``.
    rho_inf : float
        The scheme's spectral radius at infinite frequency (generalized-alpha 0-1, HHT-alpha 0.5-1).
    max_time_step : float
        Largest time step, s: below 9400 rpm 256 steps per revolution left the ball-pass
        contacts under-resolved (0.5-0.9 % in a peak-to-peak at 6300 rpm).
    settle_tolerance : float
        The steady-state test (:mod:`rotorstudy.solver.steady_state`): windows of whole forcing
        periods compared a decay time apart until their statistics change by less than this
        times the peak-to-peak.
    settle_window_revolutions, min_transient_revolutions, max_transient_revolutions : float
        The test's window, and the least and most transient before the record, in reference
        revolutions.
    record_revolutions : float
        Record length: max(record_revolutions, record_forcing_periods x forcing period), whole
        forcing periods.
    record_forcing_periods : int
        See ``record_revolutions`` (at least 2: the period test compares forcing periods).
    max_forcing_period_revolutions : float
        A longer forcing period counts as none (no period is tested).
    newton_tol : float
        Tolerance of the Newton solve on the link coordinates, m.
    newton_max : int
        Newton updates allowed per step.
    sfd_eps_limit : float
        An SFD eccentricity ratio at or above this stops the run (the ring reached its clearance).
    bound_factor : float
        A link displacement beyond this times its clearance or gap stops the run.
    chaos_test_revolutions : float
        The chaos test (:func:`rotorstudy.solver.operating_point.run_operating_point`) at a speed whose
        decay time leaves the stationarity test no verdict before the cap: the largest
        Lyapunov exponent of the state over this many revolutions (0: never tested).
    chaos_test_after_revolutions : float
        Revolutions integrated at the speed before the chaos test starts (at least
        ``min_transient_revolutions``).
    chaos_test_windows : int
        Windows the exponent is averaged over (its standard error is theirs).
    chaos_test_sigmas : float
        The state is chaotic when the exponent exceeds this many standard errors.
    """

    steps_per_revolution: int = 256
    scheme: str = "generalized_alpha"
    rho_inf: float = 0.5
    max_time_step: float = 2.5e-5
    settle_tolerance: float = 0.0025
    settle_window_revolutions: float = 10.0
    min_transient_revolutions: float = 0.0
    max_transient_revolutions: float = 400.0
    record_revolutions: float = 48.0
    record_forcing_periods: int = 3
    max_forcing_period_revolutions: float = 120.0
    newton_tol: float = 1.0e-10
    newton_max: int = 30
    sfd_eps_limit: float = 0.995
    bound_factor: float = 1000.0
    chaos_test_revolutions: float = 32.0
    chaos_test_after_revolutions: float = 64.0
    chaos_test_windows: int = 8
    chaos_test_sigmas: float = 3.0

    def __post_init__(self):
        from .schemes import SCHEMES

        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "str":
                continue
            typed = int(value) if f.type == "int" else float(value)
            if f.type == "int" and typed != value:
                raise CaseError(f"integration.{f.name}: {value!r} is not a whole number")
            object.__setattr__(self, f.name, typed)
        kind = SCHEMES.get(self.scheme)
        if kind is None:
            raise CaseError(f"integration.scheme: {self.scheme!r}; allowed: one of {', '.join(SCHEMES)}")
        lo, hi = kind.rho_range
        if not lo <= self.rho_inf <= hi:
            raise CaseError(f"integration.rho_inf: {self.rho_inf!r} for the {self.scheme} scheme; allowed: {lo:g} to {hi:g}")

    @classmethod
    def from_mapping(cls, mapping: dict | None) -> "IntegrationOptions":
        """The options of a case's ``integration`` block (validated by the case schema), the
        defaults for the keys it leaves out."""
        return cls(**(mapping or {}))

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def stepper(self) -> "StepperOptions":
        """What the time stepping reads (:mod:`.stepping`): the step, the scheme, the Newton
        solve and the stop rules."""
        return StepperOptions(**{k: getattr(self, k) for k in STEPPER_KEYS})

    @property
    def steady_state(self) -> "SteadyStateOptions":
        """What the steady-state test reads (:mod:`.steady_state`, :mod:`.operating_point`)."""
        return SteadyStateOptions(**{k: getattr(self, k) for k in STEADY_STATE_KEYS})


#: the keys of the ``integration`` block the stepper reads; the others are the steady-state test's
STEPPER_KEYS = ("steps_per_revolution", "scheme", "rho_inf", "max_time_step", "newton_tol", "newton_max",
                "sfd_eps_limit", "bound_factor")
STEADY_STATE_KEYS = tuple(f.name for f in fields(IntegrationOptions) if f.name not in STEPPER_KEYS)


def _view(name: str, keys: tuple, doc: str):
    """A frozen dataclass of some of :class:`IntegrationOptions`' fields (their types and defaults)."""
    from dataclasses import make_dataclass

    own = {f.name: f for f in fields(IntegrationOptions)}
    cls = make_dataclass(name, [(k, own[k].type, field(default=own[k].default)) for k in keys], frozen=True)
    cls.__doc__ = doc
    cls.__module__ = __name__
    return cls


StepperOptions = _view("StepperOptions", STEPPER_KEYS,
                       "The integration options the stepper reads (``IntegrationOptions.stepper``).")
SteadyStateOptions = _view("SteadyStateOptions", STEADY_STATE_KEYS,
                           "The integration options the steady-state test reads (``IntegrationOptions.steady_state``).")

#: the defaults of the ``integration`` block (:class:`IntegrationOptions`)
INTEGRATION_DEFAULTS = IntegrationOptions().as_dict()

_POSITIVE = {"type": "number", "exclusiveMinimum": 0}

#: the most steps per reference revolution a case may ask for, directly or through max_time_step
MAX_STEPS_PER_REVOLUTION = 65536
#: the highest cut-off of a reduced model's kept modes, Hz (above it nothing is left to reduce)
MAX_REDUCTION_FREQUENCY = 1.0e7
#: the longest record, reference revolutions, directly or as record_forcing_periods forcing periods
MAX_RECORD_REVOLUTIONS = 2000

CASE_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "required": ["engine"],
    "properties": {
        "engine": {"type": "string"},
        "name": {"type": "string"},
        "description": {"type": "string"},
        "speed_ratio": {"type": "number", "exclusiveMinimum": 0, "maximum": 100},
        "supports": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "variant": {"enum": ["nonlinear", "linear"]},
                "springs": {
                    "type": "object",
                    "additionalProperties": {
                        "type": "object",
                        "additionalProperties": False,
                        "properties": {k: {"type": "number", "minimum": 0} for k in ("kx", "ky", "cx", "cy")},
                    },
                },
                "sfds": {"type": "array", "items": {"type": "string"}},
            },
        },
        "bearing_clearance": _POSITIVE,
        "sfd": {
            "type": "object",
            "additionalProperties": False,
            "properties": {k: _POSITIVE for k in ("mu", "radius", "length", "clearance")},
        },
        "rub": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "enabled": {"type": "boolean"},
                "k_c": _POSITIVE,
                "friction": {"type": "number", "minimum": 0},
                "gap": _POSITIVE,
                "depth": {"type": "number", "minimum": 0},
                "angle_deg": {"type": "number"},
                "half_width_deg": {"type": "number", "exclusiveMinimum": 0, "maximum": 180},
                "n_blades": {"type": "integer", "minimum": 1, "maximum": 1000},
            },
        },
        "unbalance": {
            "type": "array",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": ["node", "value"],
                "properties": {
                    "node": {"type": "integer", "minimum": 1},
                    "value": {"type": "number", "minimum": 0},
                    "phase_deg": {"type": "number"},
                },
            },
        },
        "integration": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "steps_per_revolution": {"type": "integer", "minimum": 8, "maximum": MAX_STEPS_PER_REVOLUTION},
                "scheme": {"enum": ["generalized_alpha", "hht_alpha"]},
                "rho_inf": {"type": "number", "minimum": 0, "maximum": 1},
                "max_time_step": _POSITIVE,
                "settle_tolerance": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
                "settle_window_revolutions": {"type": "number", "exclusiveMinimum": 0, "maximum": 1000},
                "min_transient_revolutions": {"type": "number", "minimum": 0, "maximum": 20000},
                "max_transient_revolutions": {"type": "number", "minimum": 0, "maximum": 20000},
                "record_revolutions": {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_RECORD_REVOLUTIONS},
                "record_forcing_periods": {"type": "integer", "minimum": 2, "maximum": 64},
                "max_forcing_period_revolutions": {"type": "number", "exclusiveMinimum": 0, "maximum": 1000},
                "newton_tol": {"type": "number", "exclusiveMinimum": 0, "maximum": 1.0e-3},
                "newton_max": {"type": "integer", "minimum": 1, "maximum": 1000},
                "sfd_eps_limit": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
                "bound_factor": _POSITIVE,
                "chaos_test_revolutions": {"type": "number", "minimum": 0, "maximum": 20000},
                "chaos_test_after_revolutions": {"type": "number", "minimum": 0, "maximum": 20000},
                "chaos_test_windows": {"type": "integer", "minimum": 2, "maximum": 1000},
                "chaos_test_sigmas": {"type": "number", "exclusiveMinimum": 0, "maximum": 100},
            },
        },
        "record_nodes": {"type": "array", "items": {"type": "integer", "minimum": 1}, "minItems": 1},
        # fixed-interface component modes (rotorstudy.engine.reduction); null or absent: the full model
        "reduction": {
            "type": ["object", "null"],
            "additionalProperties": False,
            "required": ["max_frequency"],
            "properties": {
                "max_frequency": {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_REDUCTION_FREQUENCY},
                "keep_nodes": {"type": "array", "items": {"type": "integer", "minimum": 1}},
            },
        },
    },
}


class CaseError(ValueError):
    """A case description that cannot be run; the message names file and key."""


@dataclass
class Case:
    """Operating conditions of one engine (all SI; speeds are given per run)."""

    engine_path: str
    name: str = "case"
    speed_ratio: float | None = None
    variant: str = "nonlinear"
    springs: dict = field(default_factory=dict)
    sfds: list | None = None
    bearing_clearance: float | None = None
    sfd: dict = field(default_factory=dict)
    rub_enabled: bool = False
    rub: dict = field(default_factory=dict)
    unbalance: list = field(default_factory=list)
    integration: IntegrationOptions = field(default_factory=IntegrationOptions)
    record_nodes: list = field(default_factory=list)
    reduction: dict | None = None  # {"max_frequency": Hz, "keep_nodes": [...]}: component modes
    source_text: str = ""
    source_path: str = ""

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.source_text.encode()).hexdigest()

    def engine_overrides(self) -> dict:
        """Overrides of the engine file that this case implies."""
        out: dict = {}
        if self.bearing_clearance is not None:
            out["bearings"] = {"*": {"clearance": self.bearing_clearance}}
        if self.sfd:
            out["sfds"] = {"*": dict(self.sfd)}
        rub_values = {k: v for k, v in (self.rub or {}).items() if k != "enabled"}
        if rub_values:  # `rub: {enabled: false}` alone overrides nothing (and needs no rubs in the engine)
            out["rubs"] = {"*": rub_values}
        return out


def reference_problems(case: Case, engine) -> list:
    """One line ``key: what is wrong`` for every name or node of ``case`` that ``engine``
    does not have (SFDs, springs, unbalance and recorded nodes), empty if none."""
    out = []
    known = [f.name for f in engine.sfds]
    if case.sfds is not None:
        if case.variant == "linear" and case.sfds:
            out.append("supports.sfds: the linear support variant has no SFDs; remove the key")
        for i, name in enumerate(case.sfds):
            if name not in known:
                out.append(f"supports.sfds[{i}]: unknown SFD {name!r}; allowed: {', '.join(known) or 'none'}")
            elif case.sfds.index(name) != i:
                out.append(f"supports.sfds[{i}]: SFD {name!r} is listed twice; each may be active once")
    springs = [sp.name for sp in engine.springs]
    for name in case.springs:
        if name not in springs:
            out.append(f"supports.springs.{name}: unknown spring; allowed: {', '.join(springs)}")
    nodes = node_ranges(engine.node_z)
    spinning = ", ".join(c.name for c in engine.components if c.spool)
    for i, u in enumerate(case.unbalance):
        if u["node"] not in engine.node_z:
            out.append(f"unbalance[{i}].node: no node {u['node']}; allowed: nodes {nodes}")
        elif engine.spool_of_node(u["node"]) is None:
            out.append(f"unbalance[{i}].node: node {u['node']} is not on a spinning component; "
                       f"allowed: nodes of {spinning}")
    for i, node in enumerate(case.record_nodes):
        if node not in engine.node_z:
            out.append(f"record_nodes[{i}]: no node {node}; allowed: nodes {nodes}")
    for i, node in enumerate((case.reduction or {}).get("keep_nodes", [])):
        if node not in engine.node_z:
            out.append(f"reduction.keep_nodes[{i}]: no node {node}; allowed: nodes {nodes}")
    return out


def node_ranges(nodes) -> str:
    """Node numbers as the runs they form: ``1-7, 11-13, 21, 22`` (a run of two is two numbers)."""
    nums = sorted(int(n) for n in nodes)
    runs, start = [], None
    for k, n in enumerate(nums):
        start = n if start is None else start
        if k + 1 == len(nums) or nums[k + 1] != n + 1:
            runs.append(f"{start}-{n}" if n - start >= 2 else ", ".join(str(m) for m in range(start, n + 1)))
            start = None
    return ", ".join(runs)


def case_from_dict(doc: dict, filename: str = "<case>", base_dir: Path | None = None) -> Case:
    """Validate a case mapping and build a :class:`Case`."""
    if not isinstance(doc, dict):
        raise CaseError(f"{filename}: <top level>: expected a mapping of case keys")
    validate_against_schema(doc, CASE_SCHEMA, filename, CaseError)
    base_dir = base_dir or Path(".")
    engine_path = Path(doc["engine"])
    if not engine_path.is_absolute():
        engine_path = base_dir / engine_path
    sup = doc.get("supports", {})
    rub = dict(doc.get("rub", {}))
    try:
        integ = IntegrationOptions.from_mapping(doc.get("integration"))
    except CaseError as exc:
        raise CaseError(f"{filename}: {exc}") from None
    return Case(
        engine_path=str(engine_path),
        name=doc.get("name", Path(filename).stem),
        speed_ratio=doc.get("speed_ratio"),
        variant=sup.get("variant", "nonlinear"),
        springs=copy.deepcopy(sup.get("springs", {})),
        sfds=sup.get("sfds"),
        bearing_clearance=doc.get("bearing_clearance"),
        sfd=dict(doc.get("sfd", {})),
        rub_enabled=bool(rub.get("enabled", False)),
        rub=rub,
        unbalance=list(doc.get("unbalance", [])),
        integration=integ,
        record_nodes=list(doc.get("record_nodes", [])),
        reduction=copy.deepcopy(doc.get("reduction")),
        source_text=yaml.safe_dump(doc, sort_keys=True),
        source_path=filename,
    )


def load_case(path) -> Case:
    """Read and validate a case YAML file."""
    path = Path(path)
    try:
        doc = load_yaml(path.read_bytes())
    except OSError as exc:
        raise CaseError(f"{path}: cannot read case file: {exc}") from exc
    except yaml.YAMLError as exc:
        raise CaseError(yaml_error(path, exc)) from exc
    return case_from_dict(doc, str(path), path.parent)


__all__ = ["Case", "CaseError", "EngineError", "IntegrationOptions", "case_from_dict", "load_case",
           "reference_problems", "INTEGRATION_DEFAULTS"]
