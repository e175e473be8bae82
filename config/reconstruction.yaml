# The reconstruction search (rotorstudy.reconstruction; `rotorstudy reconstruct`): the values the
# paper leaves out, each as a factor on the engine file's value with the bounds of a sensible part.
# The targets are the engine file's own calibration block: Table 3 (1 %) and the first critical speeds
# at each rotor's own order (3 %), buildable. Damping is not a parameter: a spring's cx/cy move only
# with its kx/ky (its sourced loss factor kept). Element lengths stay: the nodes stay where the housings
# and rings are.
source: "issue 23 item 4: the search on stiffness, mass and geometry alone"
engine: config/engine.yaml
search: {generations: 60, population: 8, seed: 1, workers: 2}
parameters:
  rotor1_journals:
    components: [rotor1]
    elements: [0, 5, 6]
    keys: [od, id]
    bounds: [0.75, 1.04]
    why: "rotor1's journal sections: od up to the 50 mm bearing bores"
  rotor1_drum:
    components: [rotor1]
    elements: [1, 2, 3]
    keys: [od, id]
    bounds: [0.8, 1.1]
    why: "the compressor drum's diameter"
  rotor1_shaft:
    components: [rotor1]
    elements: [4]
    keys: [od, id]
    bounds: [0.6, 1.3]
    why: "the shaft through the combustor: its diameter"
  rotor1_shaft_bore:
    components: [rotor1]
    elements: [4]
    keys: [id]
    bounds: [0.6, 1.05]
    why: "the same shaft's wall (its bore at a kept outer diameter)"
  rotor2_ends:
    components: [rotor2]
    elements: [0, 4, 5, 6]
    keys: [od, id]
    bounds: [0.7, 1.1]
    why: "rotor2's journal and disk sections: od up to the 45 mm bearing bores"
  rotor2_inner:
    components: [rotor2]
    elements: [1, 2, 3]
    keys: [od, id]
    bounds: [0.6, 1.25]
    why: "rotor2's inner shaft inside rotor1: its diameter"
  rotor2_inner_bore:
    components: [rotor2]
    elements: [1, 2, 3]
    keys: [id]
    bounds: [0.3, 1.5]
    why: "the inner shaft's wall (its bore at a kept outer diameter)"
  rotor2_overhang:
    components: [rotor2]
    elements: [6]
    keys: [length]
    bounds: [0.5, 2.0]
    why: "how far the overhung power-turbine disk (node 16) sits behind bearing 6: its node ends the rotor, so no other node moves"
  strut_front:
    springs: [strut_front_a, strut_front_b]
    keys: [kx, ky, cx, cy]
    bounds: [0.1, 10.0]
    why: "front frame struts: not in the paper"
  strut_rear:
    springs: [strut_rear_a, strut_rear_b]
    keys: [kx, ky, cx, cy]
    bounds: [0.02, 5.0]
    why: "rear frame struts: not in the paper"
  mount_front:
    springs: [mount_front]
    keys: [kx, ky, cx, cy]
    bounds: [0.1, 10.0]
    why: "front engine mount: not in the paper"
  mount_rear:
    springs: [mount_rear]
    keys: [kx, ky, cx, cy]
    bounds: [0.1, 40.0]
    why: "rear engine mount: not in the paper"
  rings:
    point_masses: [ring1, ring2, ring3, ring4, ring5, ring6]
    keys: [mass]
    bounds: [0.5, 3.0]
    why: "outer rings with their cage flanges: masses not in the paper"
