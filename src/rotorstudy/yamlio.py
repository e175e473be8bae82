"""YAML reading shared by engine, case and study files.

PyYAML follows YAML 1.1, where ``1.5e10`` (no sign in the exponent) is a
string. Engineers write numbers that way, so the loader here resolves every
decimal or exponent number as a float, as YAML 1.2 does.
"""
from __future__ import annotations

import re

import yaml


class NumberLoader(yaml.SafeLoader):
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
