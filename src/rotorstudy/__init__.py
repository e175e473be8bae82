"""rotorstudy: nonlinear vibration of whole aeroengines (rotors, bearings, SFDs, casing, rub)."""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("rotorstudy")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"
