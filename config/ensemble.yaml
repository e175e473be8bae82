# The ensemble: buildable engines within Table 3, chosen for spread over the reconstructed factors
# (rotorstudy.ensemble.choose_members; written by `rotorstudy reconstruct --analyse RECORD --choose N`).
# Members are chosen by linear criteria only; their damping is drawn within each range's source.
source: "the reconstruction search of config/reconstruction.yaml, seed 1, 30 generations of 104 designs, Table 3 as a constraint (rotorstudy reconstruct config/reconstruction.yaml --generations 30 --frequencies constraint; 1434 s on 2 cores, AMD EPYC): 3224 designs"
search_file: config/reconstruction.yaml
record: results/reconstruction/search.nc
search_seed: 1
tolerance: 0.01
selection_seed: 7
spread: {candidates: 73, members_discrepancy: 1.75424, best_scoring_discrepancy: 3.50695}
damping:
  strut_loss_factor: {range: [0.01, 0.02], file_value: 0.015, springs: ["strut_front_a", "strut_front_b", "strut_rear_a", "strut_rear_b"],
    source: "config/engine.yaml: bolted steel frames, loss factor about 0.01-0.02 (handbook range)"}
  mount_loss_factor: {range: [0.05, 0.15], file_value: 0.1, springs: ["mount_front", "mount_rear"],
    source: "config/engine.yaml: natural rubber tan delta 0.05-0.15 at 10-100 Hz (Gent, Engineering with Rubber)"}
  rayleigh: {range: [0.5, 2], file_value: 1, components: ["*"],
    source: "config/engine.yaml's Rayleigh constants (zeta 1.2 % at 140 Hz, 2.0 % at 300 Hz, 'the order usually assumed for assembled metal structures'), a factor of 2 either way: zeta 0.6-2.4 % at 140 Hz"}
members:
  - name: m1
    design: 2886
    factors: {rotor1_journals: 0.909843041, rotor1_drum: 0.927109781, rotor1_shaft: 0.88457256, rotor1_shaft_bore: 0.848130284, rotor2_ends: 0.97347879, rotor2_inner: 0.854829503, rotor2_inner_bore: 0.770782496, rotor2_overhang: 0.878366022, strut_front: 1.02237812, strut_rear: 0.747115925, mount_front: 2.58464651, mount_rear: 1.0375853, rings: 1.28673716}
    damping: {strut_loss_factor: 0.01444, mount_loss_factor: 0.09369, rayleigh: 0.9587}
    table3_errors_percent: [0.742, 0.044, 0.562]
    critical_errors_percent: [11.83, -17.75]
  - name: m2
    design: 2756
    factors: {rotor1_journals: 0.780923179, rotor1_drum: 0.991726613, rotor1_shaft: 1.21473, rotor1_shaft_bore: 0.994208932, rotor2_ends: 0.971155063, rotor2_inner: 0.860721235, rotor2_inner_bore: 1.44074408, rotor2_overhang: 0.924423829, strut_front: 1.13730398, strut_rear: 2.66653443, mount_front: 0.3467575, mount_rear: 0.993974526, rings: 0.940612648}
    damping: {strut_loss_factor: 0.01186, mount_loss_factor: 0.06879, rayleigh: 1.391}
    table3_errors_percent: [-0.765, -0.217, 0.655]
    critical_errors_percent: [10.09, -18.90]
  - name: m3
    design: 2908
    factors: {rotor1_journals: 0.871504072, rotor1_drum: 0.871173205, rotor1_shaft: 0.941469823, rotor1_shaft_bore: 0.968073055, rotor2_ends: 0.9671619, rotor2_inner: 0.832461066, rotor2_inner_bore: 0.979004038, rotor2_overhang: 0.974605862, strut_front: 1.07965408, strut_rear: 0.2909416, mount_front: 1.45040387, mount_rear: 0.997631161, rings: 1.10674281}
    damping: {strut_loss_factor: 0.01782, mount_loss_factor: 0.1489, rayleigh: 1.149}
    table3_errors_percent: [-0.372, -0.338, 0.960]
    critical_errors_percent: [11.79, -18.45]
  - name: m4
    design: 2856
    factors: {rotor1_journals: 0.81278211, rotor1_drum: 0.94062995, rotor1_shaft: 1.02426972, rotor1_shaft_bore: 1.0034089, rotor2_ends: 1.04013608, rotor2_inner: 0.915938811, rotor2_inner_bore: 0.603221364, rotor2_overhang: 0.949577808, strut_front: 0.934071724, strut_rear: 0.729104953, mount_front: 1.79701848, mount_rear: 1.02101389, rings: 1.04555407}
    damping: {strut_loss_factor: 0.01295, mount_loss_factor: 0.104, rayleigh: 1.597}
    table3_errors_percent: [0.929, -0.011, 0.577]
    critical_errors_percent: [11.77, -17.55]
  - name: m5
    design: 2428
    factors: {rotor1_journals: 0.794304383, rotor1_drum: 0.911874917, rotor1_shaft: 0.8302036, rotor1_shaft_bore: 0.791515527, rotor2_ends: 1.03721547, rotor2_inner: 0.805036299, rotor2_inner_bore: 0.729703244, rotor2_overhang: 0.932328523, strut_front: 1.03438762, strut_rear: 1.46340297, mount_front: 1.58829055, mount_rear: 1.0477014, rings: 1.28039864}
    damping: {strut_loss_factor: 0.01637, mount_loss_factor: 0.08038, rayleigh: 1.973}
    table3_errors_percent: [0.744, -0.535, 0.765]
    critical_errors_percent: [10.70, -17.78]
  - name: m6
    design: 2036
    factors: {rotor1_journals: 0.910212635, rotor1_drum: 0.948360159, rotor1_shaft: 0.855576515, rotor1_shaft_bore: 0.755648346, rotor2_ends: 0.962999603, rotor2_inner: 0.835645605, rotor2_inner_bore: 1.11461816, rotor2_overhang: 0.904346822, strut_front: 1.12626115, strut_rear: 1.61753347, mount_front: 1.39529881, mount_rear: 1.0241773, rings: 0.587668488}
    damping: {strut_loss_factor: 0.01932, mount_loss_factor: 0.05847, rayleigh: 0.7341}
    table3_errors_percent: [0.118, 0.042, 0.914]
    critical_errors_percent: [11.49, -18.27]
  - name: m7
    design: 2681
    factors: {rotor1_journals: 0.956978956, rotor1_drum: 0.87603716, rotor1_shaft: 0.841545549, rotor1_shaft_bore: 0.985084775, rotor2_ends: 0.99842394, rotor2_inner: 0.876857547, rotor2_inner_bore: 0.589663424, rotor2_overhang: 0.979820091, strut_front: 0.970188201, strut_rear: 0.804080133, mount_front: 0.8672405, mount_rear: 0.973321927, rings: 1.16758792}
    damping: {strut_loss_factor: 0.0106, mount_loss_factor: 0.1279, rayleigh: 1.642}
    table3_errors_percent: [-0.879, -0.245, 0.198]
    critical_errors_percent: [11.75, -18.89]
  - name: m8
    design: 2852
    factors: {rotor1_journals: 0.965221213, rotor1_drum: 1.01002343, rotor1_shaft: 1.07930809, rotor1_shaft_bore: 0.976475988, rotor2_ends: 0.937919511, rotor2_inner: 1.02380561, rotor2_inner_bore: 1.14844688, rotor2_overhang: 0.924213736, strut_front: 1.03171928, strut_rear: 0.737452585, mount_front: 3.56216985, mount_rear: 0.981456163, rings: 0.691888079}
    damping: {strut_loss_factor: 0.01597, mount_loss_factor: 0.1225, rayleigh: 0.6194}
    table3_errors_percent: [-0.753, 0.092, -0.006]
    critical_errors_percent: [10.74, -18.97]
