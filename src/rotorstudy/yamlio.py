"""YAML reading and validation shared by engine, case and study files.

PyYAML follows YAML 1.1, where ``1.5e10`` (no sign in the exponent) is a
string. Engineers write numbers that way, so the loader here resolves every
decimal or exponent number as a float, as YAML 1.2 does. A key given twice in
one mapping is refused (PyYAML would keep the last silently).

:func:`validate_against_schema` checks a parsed document against a JSON
schema and reports every problem at once, one line each naming the file, the
key, the value and what is allowed; numbers must be finite everywhere.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import jsonschema
import yaml


# libyaml's parser when PyYAML has it (the wheels do): it reads the engine file, which
# every job reads, in 11 ms instead of 75 ms
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class NumberLoader(_SAFE_LOADER):
    """A safe loader that reads ``1e10``, ``1.5e10`` and ``-2E-5`` as floats and refuses
    a key repeated in one mapping."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                continue  # PyYAML reports an unhashable key itself
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark,
                    f"found duplicate key {key!r} (first on line {seen[key] + 1}); "
                    "each key may appear once", key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


NumberLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


#: the most values a YAML document may expand to (aliases counted at every place they stand): far
#: above any engine or case (the paper's engine has about 3000), far below an alias bomb's billions
MAX_EXPANDED_NODES = 1_000_000


def _expanded_size(node, memo: dict) -> int:
    """Values ``node`` stands for with every alias written out, counted without writing them."""
    key = id(node)
    if key not in memo:
        memo[key] = 0  # a node that contains itself (a recursive alias) counts once
        if isinstance(node, yaml.MappingNode):
            size = 1 + sum(_expanded_size(k, memo) + _expanded_size(v, memo) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            size = 1 + sum(_expanded_size(v, memo) for v in node.value)
        else:
            size = 1
        memo[key] = size
    return memo[key]


def load_yaml(text):
    """Parse YAML text (or bytes) with :class:`NumberLoader`. Aliases are allowed, but a document
    that would expand to more than ``MAX_EXPANDED_NODES`` values is refused before anything is
    built (nested aliases expand exponentially: a 1 KB "billion laughs" document)."""
    node = yaml.compose(text, Loader=_SAFE_LOADER)
    if node is not None:
        size = _expanded_size(node, {})
        if size > MAX_EXPANDED_NODES:
            raise yaml.YAMLError(f"the document expands to {size:.3g} values through its aliases (*name); allowed: at "
                                 f"most {MAX_EXPANDED_NODES:.0e} (write the values out, or use fewer nested aliases)")
    return yaml.load(text, Loader=NumberLoader)


def yaml_error(path, exc) -> str:
    """A YAML reader's error as one message that names the file and the line: ``<path>: not valid
    YAML: line L, column C: <problem>`` (and, where the problem is a tab, that YAML indents with
    spaces only)."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    text = f"{path}: not valid YAML: {where}{problem}"
    try:
        lines = Path(path).read_text(errors="replace").split("\n") if mark is not None else []
    except OSError:
        lines = []
    line = lines[mark.line] if mark is not None and mark.line < len(lines) else ""
    if (mark is not None and "\t" in line[:mark.column + 1]) or "tab" in problem:
        text += " (a tab: YAML indents with spaces only)"
    context = getattr(exc, "context", None)
    return text + (f"; {context}" if context else "")


#: the longest value a message repeats; a longer one is cut, so that a huge value cannot flood it
MAX_VALUE_CHARS = 200


def short_repr(value) -> str:
    """``repr(value)``, cut to ``MAX_VALUE_CHARS`` with the length it had."""
    text = repr(value)
    return text if len(text) <= MAX_VALUE_CHARS else f"{text[:MAX_VALUE_CHARS]}... ({len(text)} characters)"


_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9][0-9_]*)?\.?[0-9_]*[eE][-+]?[0-9]+$")


def numbers_as_floats(obj):
    """Turn strings such as ``'1.5e10'`` (YAML 1.1 leaves them strings) into floats, recursively.

    For documents that were parsed by another YAML reader, e.g. Snakemake's
    ``configfile``; returns the converted object (dicts and lists in place).
    """
    if isinstance(obj, dict):
        for k, v in obj.items():
            obj[k] = numbers_as_floats(v)
        return obj
    if isinstance(obj, list):
        for i, v in enumerate(obj):
            obj[i] = numbers_as_floats(v)
        return obj
    if isinstance(obj, str) and _FLOAT_12.match(obj):
        try:
            return float(obj)
        except ValueError:
            return obj
    return obj


def key_path(path) -> str:
    """``['components', 0, 'E']`` -> ``components[0].E``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "<top level>"


def non_finite_numbers(obj, path=()):
    """``(path, value)`` of every NaN or infinite number in a parsed document."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from non_finite_numbers(v, (*path, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from non_finite_numbers(v, (*path, i))
    elif isinstance(obj, float) and not math.isfinite(obj):
        yield path, obj


_BOUND_WORDS = {"exclusiveMinimum": "> ", "minimum": ">= ", "maximum": "<= ", "exclusiveMaximum": "< "}


def _describe(err) -> str:
    rule = err.validator
    if rule == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}).keys())
        return f"{err.message}; allowed keys: {', '.join(allowed)}"
    if rule in _BOUND_WORDS:
        return f"value {short_repr(err.instance)} is out of range; allowed: {_BOUND_WORDS[rule]}{err.validator_value}"
    message = err.message
    if len(message) > 2 * MAX_VALUE_CHARS:  # jsonschema repeats the whole value
        message = f"{message[:MAX_VALUE_CHARS]}... ({len(message)} characters)"
    return message


def schema_problems(doc, schema: dict, prefix=(), finite=True) -> list:
    """One line ``key: what is wrong`` per problem of ``doc`` against ``schema``, non-finite
    numbers first unless ``finite`` is false (keys below ``prefix``)."""
    bad = list(non_finite_numbers(doc)) if finite else []
    lines = [f"{key_path((*prefix, *p))}: value {v!r} is not a finite number; allowed: finite numbers"
             for p, v in bad]
    skip = {tuple(p) for p, _ in bad}
    validator = jsonschema.Draft202012Validator(schema)
    for err in sorted(validator.iter_errors(doc), key=lambda e: [str(x) for x in e.absolute_path]):
        if tuple(err.absolute_path) in skip:
            continue
        lines.append(f"{key_path((*prefix, *err.absolute_path))}: {_describe(err)}")
    return lines


def raise_problems(filename: str, lines: list, error_cls=ValueError) -> None:
    """Raise ``error_cls`` with every problem, one line each, each naming ``filename``."""
    if lines:
        raise error_cls("\n".join(f"{filename}: {line}" for line in lines))


def validate_against_schema(doc, schema: dict, filename: str, error_cls=ValueError, prefix=()) -> None:
    """Raise ``error_cls`` naming file, key and rule for every schema violation and every
    non-finite number of ``doc`` (all of them, one line each)."""
    raise_problems(filename, schema_problems(doc, schema, prefix), error_cls)
