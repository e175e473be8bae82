# The ensemble: buildable engines within Table 3, chosen for spread over the reconstructed factors
# (rotorstudy.ensemble.choose_members; written by `rotorstudy reconstruct --analyse RECORD --choose N`).
source: "to be chosen"
search_file: config/reconstruction.yaml
record: results/reconstruction/search.nc
search_seed: 1
tolerance: 0.01
selection_seed: 7
damping:
  strut_loss_factor: {range: [0.01, 0.02], file_value: 0.015, springs: [strut_front_a, strut_front_b, strut_rear_a, strut_rear_b],
    source: "config/engine.yaml: bolted steel frames, loss factor about 0.01-0.02 (handbook range)"}
  mount_loss_factor: {range: [0.05, 0.15], file_value: 0.10, springs: [mount_front, mount_rear],
    source: "config/engine.yaml: natural rubber tan delta 0.05-0.15 at 10-100 Hz (Gent, Engineering with Rubber)"}
  rayleigh: {range: [0.5, 2.0], file_value: 1.0, components: ["*"],
    source: "config/engine.yaml's Rayleigh constants (zeta 1.2 % at 140 Hz, 2.0 % at 300 Hz, 'the order usually assumed for assembled metal structures'), a factor of 2 either way: zeta 0.6-2.4 % at 140 Hz"}
members: []
