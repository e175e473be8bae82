# A one-member ensemble for the tests (tests/test_ensemble.py, tests/test_workflow.py): its member is
# made by hand (design -1: not from a search record), its factors inside the search file's bounds and
# its damping inside the ranges.
source: "tests: a hand-made member"
search_file: config/reconstruction.yaml
record: ""
search_seed: -1
tolerance: 0.05
selection_seed: 7
damping:
  strut_loss_factor: {range: [0.01, 0.02], file_value: 0.015, springs: [strut_front_a, strut_front_b, strut_rear_a, strut_rear_b],
    source: "config/engine.yaml: bolted steel frames, loss factor about 0.01-0.02"}
  mount_loss_factor: {range: [0.05, 0.15], file_value: 0.10, springs: [mount_front, mount_rear],
    source: "config/engine.yaml: natural rubber tan delta 0.05-0.15"}
  rayleigh: {range: [0.5, 2.0], file_value: 1.0, components: ["*"], source: "config/engine.yaml's Rayleigh constants, a factor of 2 either way"}
members:
  - name: m1
    design: -1
    factors: {rotor1_journals: 1.0, rotor1_drum: 1.0, rotor1_shaft: 1.02, rotor1_shaft_bore: 1.0, rotor2_ends: 1.0,
              rotor2_inner: 1.0, rotor2_inner_bore: 1.0, rotor2_overhang: 1.0, strut_front: 1.0, strut_rear: 1.0,
              mount_front: 1.1, mount_rear: 1.0, rings: 1.2}
    damping: {strut_loss_factor: 0.02, mount_loss_factor: 0.05, rayleigh: 1.5}
    table3_errors_percent: []
    critical_errors_percent: []
