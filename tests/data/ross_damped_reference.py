"""Writes ross_damped_reference.json: ROSS's damped modal analysis of a held-out rotor, the
reference of tests/test_linear_bearing.py::test_damped_modes_of_a_rotor_on_cross_coupled_bearings_match_ross.

Not run by the test suite (ROSS is not a dependency of rotorstudy): run it by hand in a venv with
``pip install ross-rotordynamics 'plotly<6'`` (ROSS 2.3.0 was used) as
``python tests/data/ross_damped_reference.py``.

The rotor is Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines* (CUP 2010),
Example 5.9.2 (a 1.5 m, 50 mm steel shaft in six Timoshenko elements, disks of 280 and 350 mm at
0.5 m and 1 m), on two bearings with cross-coupled stiffness and damping (the values below, of
a fluid-film bearing's size; not the book's): the damped frequencies then differ from the
natural ones, which is what the test checks.
"""
import json
from pathlib import Path

import numpy as np
import ross as rs

E, G, RHO = 211e9, 81.2e9, 7810.0
BEARING = dict(kxx=1.0e6, kyy=0.8e6, kxy=0.1e6, kyx=-0.08e6, cxx=1500.0, cyy=1200.0, cxy=100.0, cyx=80.0)
SPEEDS_RPM = [0.0, 4000.0]
N_MODES = 6

steel = rs.Material(name="friswell_steel", rho=RHO, E=E, G_s=G)
shaft = [rs.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel, shear_effects=True, rotary_inertia=True,
                         gyroscopic=True) for _ in range(6)]
disks = [rs.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28),
         rs.DiskElement.from_geometry(n=4, material=steel, width=0.07, i_d=0.05, o_d=0.35)]
bearings = [rs.BearingElement(n=n, **BEARING) for n in (0, 6)]
rotor = rs.Rotor(shaft, disks, bearings)
out = dict(source=f"ROSS {rs.__version__} (petrobras/ross), Rotor.run_modal, this script", rotor=__doc__.split("\n\n")[2],
           bearing=BEARING, E=E, G=G, rho=RHO, speeds={})

def lateral(modal) -> np.ndarray:
    """Which modes are lateral: ROSS's nodes have 6 DOFs (x, y, z, alpha, beta, theta); the axial
    (z) and torsional (theta) modes, which rotorstudy's 4-DOF beam does not have, are left out."""
    n = modal.ndof
    disp = np.abs(modal.evectors[:n])
    other = np.zeros(n, bool)
    other[2::6] = other[5::6] = True
    return disp[other].max(axis=0) < 1e-6 * disp.max(axis=0)


for rpm in SPEEDS_RPM:
    modal = rotor.run_modal(speed=rpm * np.pi / 30.0, num_modes=2 * N_MODES + 8)
    keep = np.nonzero(lateral(modal))[0][:N_MODES]
    out["speeds"][str(rpm)] = dict(wn_rad_s=[float(x) for x in modal.wn[keep]],
                                   wd_rad_s=[float(x) for x in modal.wd[keep]],
                                   log_dec=[float(x) for x in modal.log_dec[keep]],
                                   damping_ratio=[float(x) for x in modal.damping_ratio[keep]])
path = Path(__file__).with_suffix(".json")
path.write_text(json.dumps(out, indent=1) + "\n")
print(json.dumps(out["speeds"], indent=1))
