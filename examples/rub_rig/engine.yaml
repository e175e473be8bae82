# An example of an engine of one's own: a single-spool rub test rig, not the paper's engine.
# A 0.6 m shaft with a bladed disk at mid-span on two ball bearings; the drive-end bearing's
# outer ring sits in a squeeze-film damper with a squirrel cage, the other in a plain cage;
# a casing ring around the disk, on two mounts, against which the 16 blades can rub.
# All values assumed: a laboratory rig of this size (shaft 40 mm, disk 8 kg).
name: single-spool rub rig (example)
spools:
  shaft: {speed_ratio: 1.0, source: assumed}
components:
  - name: shaft
    spool: shaft
    z0: 0.0
    z0_source: assumed
    nodes: [1, 2, 3, 4, 5, 6, 7]
    material: {E: 2.1e11, nu: 0.3, rho: 7850, source: "assumed: steel"}
    rayleigh: {alpha: 2.0, beta: 1.0e-5, source: assumed}
    elements:
      - {length: 0.10, od: 0.040, id: 0.0, source: assumed}
      - {length: 0.10, od: 0.040, id: 0.0, source: assumed}
      - {length: 0.10, od: 0.040, id: 0.0, source: assumed}
      - {length: 0.10, od: 0.040, id: 0.0, source: assumed}
      - {length: 0.10, od: 0.040, id: 0.0, source: assumed}
      - {length: 0.10, od: 0.040, id: 0.0, source: assumed}
  - name: casing
    z0: 0.2
    z0_source: assumed
    nodes: [11, 12, 13]
    material: {E: 2.1e11, nu: 0.3, rho: 7850, source: "assumed: steel"}
    rayleigh: {alpha: 5.0, beta: 2.0e-5, source: assumed}
    elements:
      - {length: 0.10, od: 0.40, id: 0.38, source: assumed}
      - {length: 0.10, od: 0.40, id: 0.38, source: assumed}
disks:
  - {node: 4, mass: 8.0, Id: 0.04, Ip: 0.08, source: "assumed: a 0.2 m bladed disk"}
point_masses:
  - {node: 21, name: ring_drive, mass: 0.3, z: 0.0, source: assumed}
  - {node: 22, name: ring_free, mass: 0.3, z: 0.6, source: assumed}
springs:
  - {name: cage_drive, nodes: [21, ground], kx: 1.0e7, ky: 1.0e7, source: "assumed: squirrel cage"}
  - {name: cage_free, nodes: [22, ground], kx: 5.0e7, ky: 5.0e7, source: assumed}
  - {name: mount_a, nodes: [11, ground], kx: 5.0e7, ky: 5.0e7, cx: 2.0e3, cy: 2.0e3, source: assumed}
  - {name: mount_b, nodes: [13, ground], kx: 5.0e7, ky: 5.0e7, cx: 2.0e3, cy: 2.0e3, source: assumed}
bearings:
  - {name: brg_drive, rotor: 1, ring: 21, n_rolling: 10, c_b: 1.0e10, clearance: 2.0e-6, r_inner: 0.020,
     r_outer: 0.032, exponent: 1.5, linear_stiffness: 2.0e8, source: "assumed: a 6208-size ball bearing"}
  - {name: brg_free, rotor: 7, ring: 22, n_rolling: 10, c_b: 1.0e10, clearance: 2.0e-6, r_inner: 0.020,
     r_outer: 0.032, exponent: 1.5, linear_stiffness: 2.0e8, source: "assumed: a 6208-size ball bearing"}
sfds:
  - {name: sfd_drive, ring: 21, housing: 11, mu: 1.0e-2, radius: 0.04, length: 0.015, clearance: 1.0e-4,
     source: "assumed: like the paper's SFDs"}
rubs:
  - {name: blade_rub, disk: 4, casing: 12, n_blades: 16, k_c: 5.0e8, friction: 0.2, gap: 2.0e-5, depth: 5.0e-6,
     angle_deg: 270.0, half_width_deg: 10.0, source: assumed}
gravity: {g: 9.81, direction: [0.0, -1.0], source: standard}
