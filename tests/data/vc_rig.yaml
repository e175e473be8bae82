# The single-rotor rig under gravity: a rotor on two ball bearings (12 balls, 2 um clearance; no SFD)
# straight to ground. Unforced but by its bearings' varying compliance, whose forcing period is 2/9 of a
# revolution (VC order 4.5): the steady-state test's held-out VC rig (tests/test_steady_state.py).
name: VC rig (single rotor on two ball bearings, under gravity)
gravity: {g: 9.81, direction: [0.0, -1.0], source: standard}
spools:
  shaft: {speed_ratio: 1.0, source: assumed}
components:
  - name: shaft
    spool: shaft
    nodes: [1, 2, 3, 4, 5]
    material: {E: 2.1e11, nu: 0.3, rho: 7850, source: assumed}
    rayleigh: {alpha: 1.0, beta: 1.0e-5, source: assumed}
    elements:
      - {length: 0.1, od: 0.03, id: 0.0, source: assumed}
      - {length: 0.1, od: 0.03, id: 0.0, source: assumed}
      - {length: 0.1, od: 0.03, id: 0.0, source: assumed}
      - {length: 0.1, od: 0.03, id: 0.0, source: assumed}
disks:
  - {node: 3, mass: 4.0, Id: 0.01, Ip: 0.02, source: assumed}
point_masses:
  - {node: 11, name: ringA, mass: 0.2, z: 0.0, source: assumed}
  - {node: 12, name: ringB, mass: 0.2, z: 0.4, source: assumed}
springs:
  - {name: cageA, nodes: [11, ground], kx: 2.0e7, ky: 2.0e7, source: assumed}
  - {name: cageB, nodes: [12, ground], kx: 2.0e7, ky: 2.0e7, source: assumed}
bearings:
  - {name: brgA, rotor: 1, ring: 11, n_rolling: 12, c_b: 1.0e10, clearance: 2.0e-6, r_inner: 0.015, r_outer: 0.025,
     exponent: 1.5, linear_stiffness: 1.0e10, source: assumed}
  - {name: brgB, rotor: 5, ring: 12, n_rolling: 12, c_b: 1.0e10, clearance: 2.0e-6, r_inner: 0.015, r_outer: 0.025,
     exponent: 1.5, linear_stiffness: 1.0e10, source: assumed}
