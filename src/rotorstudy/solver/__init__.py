"""Time integration of the nonlinear engine model at given speeds.

The names below are imported on first use (PEP 562), so that the case reader
(:mod:`.case`) can be imported without the integrator and Numba: the workflow's
config checks build the study's DAG with it alone.
"""
from .. import lazy_names

_WHERE = {
    "Case": "case", "CaseError": "case", "case_from_dict": "case", "load_case": "case",
    "Record": "state", "Settling": "state", "State": "state", "restart_state": "state", "start_state": "state",
    "advance": "stepping", "run_operating_point": "operating_point", "section_clocks": "operating_point",
    "SimulationError": "system", "System": "system", "build_system": "system", "set_time_step": "system",
    "static_equilibrium": "system",
}

__all__ = sorted(_WHERE)


__getattr__, __dir__ = lazy_names(__name__, _WHERE)
