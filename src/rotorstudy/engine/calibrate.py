"""Calibration of the reconstructed engine values to the paper's linear results.

The engine file's ``calibration`` block lists named factors, each multiplying
some reconstructed values (element diameters of a component, spring
stiffnesses), and the target natural frequencies. :func:`calibrate` finds the
factors that make the linear model (bearings as linear links, standstill, no
damping) reproduce the targets, by least squares on the log of the factors
with a weak pull towards 1 so that the reconstruction changes no more than it
must. :func:`write_factors` puts the result back into the YAML text.
"""
from __future__ import annotations

import copy
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from ..yamlio import load_yaml
from .assembly import assemble
from .modal import undamped_frequencies
from .model import EngineError, build_engine


def distinct_frequencies(freqs: np.ndarray, rtol: float = 1e-6) -> np.ndarray:
    """Drop repeated eigenvalues (the x/y pairs of an isotropic, non-spinning model)."""
    out: list[float] = []
    for f in np.sort(freqs):
        if not out or abs(f - out[-1]) > rtol * max(f, 1.0):
            out.append(float(f))
    return np.array(out)


def linear_frequencies(doc: dict, n: int, filename: str = "<engine>") -> np.ndarray:
    """Lowest ``n`` distinct undamped frequencies (Hz) of the engine's linear model."""
    engine = build_engine(doc, filename)
    return distinct_frequencies(undamped_frequencies(assemble(engine, bearings_linear=True)))[:n]


@dataclass
class CalibrationResult:
    factors: dict
    frequencies_hz: np.ndarray
    targets_hz: np.ndarray

    @property
    def errors_percent(self) -> np.ndarray:
        return 100.0 * (self.frequencies_hz / self.targets_hz - 1.0)


def calibrate(path, regularisation: float = 1e-3) -> CalibrationResult:
    """Fit the calibration factors of an engine file to its target frequencies."""
    path = Path(path)
    doc = load_yaml(path.read_bytes())
    cal = doc.get("calibration")
    if not cal or "targets_hz" not in cal:
        raise EngineError(f"{path}: calibration.targets_hz: missing; nothing to calibrate against")
    targets = np.asarray(cal["targets_hz"], float)
    names = list(cal["factors"])
    lo = np.log([cal["factors"][k].get("bounds", [1e-3, 1e3])[0] for k in names])
    hi = np.log([cal["factors"][k].get("bounds", [1e-3, 1e3])[1] for k in names])
    x0 = np.clip(np.log([cal["factors"][k]["value"] for k in names]), lo + 1e-9, hi - 1e-9)

    def doc_with(x):
        d = copy.deepcopy(doc)
        for k, v in zip(names, np.exp(x)):
            d["calibration"]["factors"][k]["value"] = float(v)
        return d

    def residual(x):
        f = linear_frequencies(doc_with(x), len(targets), str(path))
        return np.concatenate([f / targets - 1.0, regularisation * x])

    sol = least_squares(residual, x0, bounds=(lo, hi), x_scale=1.0, diff_step=1e-6, xtol=1e-12, ftol=1e-12)
    factors = {k: float(v) for k, v in zip(names, np.exp(sol.x))}
    freqs = linear_frequencies(doc_with(sol.x), len(targets), str(path))
    return CalibrationResult(factors=factors, frequencies_hz=freqs, targets_hz=targets)


def write_factors(path, factors: dict) -> None:
    """Replace the ``value`` of each calibration factor in the YAML file, keeping its layout."""
    path = Path(path)
    text = path.read_text()
    start = text.find("\ncalibration:")
    if start < 0:
        raise EngineError(f"{path}: calibration: no calibration block to write into")
    head, block = text[:start], text[start:]
    for name, value in factors.items():
        pattern = re.compile(rf"(^\s+{re.escape(name)}:\s*\{{\s*value:\s*)([^,}}]+)", re.M)
        block, count = pattern.subn(lambda m: f"{m.group(1)}{value:.6g}", block)
        if count != 1:
            raise EngineError(f"{path}: calibration.factors.{name}: expected one '{{value: ...}}' line, found {count}")
    path.write_text(head + block)
