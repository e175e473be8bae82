"""YAML reading shared by engine, case and study files.

PyYAML follows YAML 1.1, where ``1.5e10`` (no sign in the exponent) is a
string. Engineers write numbers that way, so the loader here resolves every
decimal or exponent number as a float, as YAML 1.2 does.
"""
from __future__ import annotations

import re

import yaml


# libyaml's parser when PyYAML has it (the wheels do): it reads the engine file, which
# every job reads, in 11 ms instead of 75 ms
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class NumberLoader(_SAFE_LOADER):
    """A safe loader that reads ``1e10``, ``1.5e10`` and ``-2E-5`` as floats."""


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


def load_yaml(text):
    """Parse YAML text (or bytes) with :class:`NumberLoader`."""
    return yaml.load(text, Loader=NumberLoader)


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
