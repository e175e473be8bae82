"""Engine description, FE elements, assembly and linear (modal) analysis."""
from .assembly import Assembly, DofMap, assemble
from .elements import BeamElement, Disk, PointMass, Spring, shear_coefficient
from .modal import Campbell, Modes, campbell, modal_analysis, spool_speeds, undamped_frequencies
from .model import Engine, EngineError, load_engine

__all__ = [
    "Assembly", "DofMap", "assemble", "BeamElement", "Disk", "PointMass", "Spring",
    "shear_coefficient", "Campbell", "Modes", "campbell", "modal_analysis", "spool_speeds",
    "undamped_frequencies", "Engine", "EngineError", "load_engine",
]
