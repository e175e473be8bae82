"""Link forces: rolling bearing, squeeze-film damper, blade-casing rub, linear bearing/seal.

Per link kind, :mod:`.kinds` holds its engine entry, parameter layout and link-table row (NumPy
only) and a module here (:mod:`.bearing`, :mod:`.sfd`, :mod:`.rub`, :mod:`.linear_bearing`) its
Numba kernels, checked public function and readable reference twin; :mod:`.links` evaluates a whole link table for the integrator and
:mod:`.common` holds what the kinds share. The public functions take scalars in SI units
(angles in radians), check their input and return ``(fx, fy)``: the force on the *first* body
of the relative coordinate; the second body receives the opposite force.
"""
from __future__ import annotations

import math

from .. import lazy_names

# the kernels are imported on first use (PEP 562), so that :mod:`.kinds` (the engine reader's)
# imports no Numba
_WHERE = {
    "bearing_force": "bearing", "bearing_force_reference": "bearing", "bearing_kernel": "bearing",
    "ForceInputError": "common", "cos_sin": "common",
    "linear_bearing_force": "linear_bearing", "linear_bearing_force_reference": "linear_bearing",
    "rub_force": "rub", "rub_force_reference": "rub", "rub_kernel": "rub",
    "half_film_integrals": "sfd", "sfd_force": "sfd", "sfd_force_reference": "sfd", "sfd_kernel": "sfd",
    "sommerfeld_integrals": "sfd",
}


__getattr__, __dir__ = lazy_names(__name__, _WHERE)


def unbalance_force(t, omega, unbalance, phase=0.0):
    """Unbalance force ``m e omega^2 (cos(omega t + phase), sin(omega t + phase))``, N.

    Parameters
    ----------
    unbalance : float
        Mass times eccentricity, kg m.
    """
    a = unbalance * omega * omega
    return a * math.cos(omega * t + phase), a * math.sin(omega * t + phase)


__all__ = [
    "ForceInputError", "bearing_force", "sfd_force", "rub_force", "linear_bearing_force", "unbalance_force",
    "bearing_kernel", "sfd_kernel", "rub_kernel", "sommerfeld_integrals", "half_film_integrals", "cos_sin",
    "bearing_force_reference", "sfd_force_reference", "rub_force_reference", "linear_bearing_force_reference",
]
