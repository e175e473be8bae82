# The paper's studies (Sections 3 and 4) as data. `snakemake -j2` runs them all.
# Every case of a study is `defaults`, then its support group, then its own keys
# (deep-merged). Case keys are those of a case file (see config/README.md).
# Values marked "assumed" are not in the paper.

engine: config/engine.yaml

# Table 5: support (squirrel-cage) stiffness at the six supports, N/m
support_groups:
  group1: {cage1: 1.0e8, cage2: 2.5e7, cage3: 2.5e7, cage4: 2.5e7, cage5: 1.0e8, cage6: 2.5e7}
  group2: {cage1: 5.0e7, cage2: 1.5e7, cage3: 1.5e7, cage4: 1.0e7, cage5: 5.0e7, cage6: 1.5e7}

# Section 4.1: SFDs on bearings 2, 3, 4, 6; speed ratio 1.5; unbalances at nodes 5 and 14
defaults:
  speed_ratio: 1.5
  supports: {variant: nonlinear, sfds: [sfd2, sfd3, sfd4, sfd6]}
  bearing_clearance: 1.0e-6
  unbalance:
    - {node: 5, value: 1.0e-5}
    - {node: 14, value: 2.0e-5}
  rub: {enabled: false}
  integration:
    steps_per_revolution: 256     # assumed: halving dt changes the RMS amplitude by < 0.5 % (tests/test_solver.py)
    rho_inf: 0.5                  # assumed: damps contact modes far above the response (algorithmic damping 1e-4 at 7x, 2e-3 at 20x)
    # steady state: windows of whole forcing periods (30 rotor1 revolutions at speed ratio 1.5 with
    # the bearings' ball-pass frequencies; 20 at ratio 1) compared at least one decay time of the
    # least-damped linearised mode apart, until their max/min/mean change by < settle_tolerance x p-p
    settle_tolerance: 0.0025      # assumed: leaves at most ~1 % of the peak-to-peak in the record (3.2 x tolerance)
    max_transient_revolutions: 400  # per continued speed; reaching it marks the speed "unsettled"
    record_forcing_periods: 3     # the record shows periods of up to 2 forcing periods repeating
    record_revolutions: 48        # at least (the linear-support studies have a 3-revolution forcing period)
  record_nodes: [5, 14]
  # reduced model (rotorstudy.engine.reduction): the link, unbalance and recorded translations as
  # interface, fixed-interface modes up to 10 kHz. Assumed; checked against the full model:
  # peak-to-peak within 0.5 % after the same transient (tests/test_reduction.py), same regimes
  # (benchmarks/reduced_model.py); the step is 21-41 % cheaper. Remove the key for the full model.
  reduction: {max_frequency: 10000.0}

# Speed sweeps: omega1 from 6300 to 42300 rpm on a 150 rpm grid (241 speeds)
sweep:
  rpm_start: 6300.0
  rpm_stop: 42300.0
  rpm_step: 150.0
  chunk_size: 121                 # speeds per job: 2 jobs per sweep (a job's start-up costs about 3 s)
  chunk_start: chained            # each chunk continues the one before it in its direction: one run-up, one
                                  # branch (static: every chunk from the static equilibrium, in parallel)
  first_max_transient_revolutions: 1200  # cap at the first speed of a sweep, which starts from the static equilibrium
  direction: up                   # up, down or both (run-up and run-down branches)
  # regime labels (rotorstudy.analysis.regimes): period-n if the Poincare set (once per common
  # period) repeats within rel_tol x peak-to-peak; else chaotic if the 0-1 test K >= k_chaos
  # (y sampled samples_per_revolution times per revolution); else quasi-periodic
  classification: {rel_tol: 0.02, floor_rel: 1.0e-3, k_chaos: 0.8, samples_per_revolution: 4}

# Bifurcation studies: each gathers to results/sweeps/<study>.nc and draws its figures
studies:
  norub_g1_c1um:
    description: "no rub, Group1 supports, bearing clearance 1 um"
    group: group1
    case: {bearing_clearance: 1.0e-6}
    figures: {fig10a: {node: 5, spool: rotor1}, fig11a: {node: 14, spool: rotor2}}
  norub_g1_c10um:
    description: "no rub, Group1 supports, bearing clearance 10 um"
    group: group1
    case: {bearing_clearance: 1.0e-5}
    figures: {fig10b: {node: 5, spool: rotor1}, fig11b: {node: 14, spool: rotor2}}
  norub_g2_c1um:
    description: "no rub, Group2 supports, bearing clearance 1 um"
    group: group2
    case: {bearing_clearance: 1.0e-6}
    figures: {fig10c: {node: 5, spool: rotor1}, fig11c: {node: 14, spool: rotor2}}
  linrub_kc_high:
    description: "linear supports (Group2 springs), rub k_c = 1e9 N/m (higher; assumed, as Sec 4.2.2)"
    group: group2
    case:
      supports: {variant: linear, sfds: []}
      rub: {enabled: true, k_c: 1.0e9, n_blades: 20, friction: 0.3, gap: 1.0e-6, depth: 5.0e-6, angle_deg: 180.0, half_width_deg: 5.0}
    figures: {fig14a: {node: 5, spool: rotor1}, fig15a: {node: 14, spool: rotor2}}
  linrub_kc_low:
    # the paper gives no value; 2e8 N/m is the lowest of the rub-stiffness map at which node 5 whirls
    # forward at every speed: at 1e8 N/m friction drives it into backward whirl (dry whip) from about
    # 19000 rpm on, which the paper does not report for its lower stiffness (map: results/tables/
    # rub_stiffness_map.csv)
    description: "linear supports (Group2 springs), rub k_c = 2e8 N/m (lower; assumed, see the rub-stiffness map)"
    group: group2
    case:
      supports: {variant: linear, sfds: []}
      rub: {enabled: true, k_c: 2.0e8, n_blades: 20, friction: 0.3, gap: 1.0e-6, depth: 5.0e-6, angle_deg: 180.0, half_width_deg: 5.0}
    figures: {fig14b: {node: 5, spool: rotor1}, fig15b: {node: 14, spool: rotor2}}
  nlrub_r15_c1um:
    description: "nonlinear supports (Group2) + rub k_c = 1e9 N/m, speed ratio 1.5, clearance 1 um"
    group: group2
    case:
      speed_ratio: 1.5
      bearing_clearance: 1.0e-6
      rub: {enabled: true, k_c: 1.0e9}
    figures: {fig16a: {node: 5, spool: rotor1}, fig17a: {node: 14, spool: rotor2}}
  nlrub_r10_c1um:
    description: "nonlinear supports (Group2) + rub k_c = 1e9 N/m, speed ratio 1.0, clearance 1 um"
    group: group2
    case:
      speed_ratio: 1.0
      bearing_clearance: 1.0e-6
      rub: {enabled: true, k_c: 1.0e9}
    figures: {fig16b: {node: 5, spool: rotor1}, fig17b: {node: 14, spool: rotor2}}
  nlrub_r15_c10um:
    description: "nonlinear supports (Group2) + rub k_c = 1e9 N/m, speed ratio 1.5, clearance 10 um (larger; assumed as Fig 10b)"
    group: group2
    case:
      speed_ratio: 1.5
      bearing_clearance: 1.0e-5
      rub: {enabled: true, k_c: 1.0e9}
    figures: {fig16c: {node: 5, spool: rotor1}, fig17c: {node: 14, spool: rotor2}}
  nlrub_r10_c10um:
    description: "nonlinear supports (Group2) + rub k_c = 1e9 N/m, speed ratio 1.0, clearance 10 um"
    group: group2
    case:
      speed_ratio: 1.0
      bearing_clearance: 1.0e-5
      rub: {enabled: true, k_c: 1.0e9}
    figures: {fig16d: {node: 5, spool: rotor1}, fig17d: {node: 14, spool: rotor2}}

# The paper's conclusions (Sec 5) and Section 4's quantitative claims as criteria on this study's results
# (rotorstudy.conclusions): results/tables/conclusions.csv and .md. roles: the study of each role the
# criteria name (config/paper_conclusions.yaml says what each role is)
conclusions:
  claims: config/paper_conclusions.yaml
  roles:
    norub_stiff_small: norub_g1_c1um
    norub_stiff_large: norub_g1_c10um
    norub_soft_small: norub_g2_c1um
    linrub_high: linrub_kc_high
    linrub_low: linrub_kc_low
    nlrub_r15_small: nlrub_r15_c1um
    nlrub_r10_small: nlrub_r10_c1um
    nlrub_r15_large: nlrub_r15_c10um
    nlrub_r10_large: nlrub_r10_c10um

# Step convergence (`snakemake -j2 convergence`, not in the default target): every 8th speed of each study's
# run-up rerun at 4x the steps per revolution from the state it started from in the study:
# results/tables/step_convergence.csv and .md, results/figures/convergence/ (changed speeds marked).
# every: 8, assumed (about 30 speeds a study, every regime interval of the paper sampled at least once at
# the 150-rpm grid); factor: 4, assumed (two halvings: a second-order scheme's error falls 16-fold)
convergence:
  every: 8
  factor: 4

# The ensemble (`snakemake -j2 ensemble`, not in the default target): the members of config/ensemble.yaml
# (buildable engines within Table 3, chosen for spread; rotorstudy.ensemble) and the engine file itself
# (member `default`) each run the studies the conclusions name on a coarser grid, and the SFD study;
# results/ensemble/ has each member's tables and conclusions and the ensemble's own tables and figures.
# rpm_step: the coarse grid (21 speeds a study; the studies' own grid is 150 rpm), assumed: the regime
# intervals the paper names are 900 rpm or wider apart
ensemble:
  members: config/ensemble.yaml
  sweep: {rpm_step: 1800.0}
  sfd_speeds: [resonance]   # the SFD cases at the no-oil resonance only (the conclusions read it); add paper for both

# Parameter maps: one sweep per value and support variant on a coarser grid, drawn as a regime map
maps:
  rub_stiffness_map:
    description: "rub stiffness against speed: where friction-driven backward whirl (dry whip) sets in"
    parameter: {key: rub.k_c, values: [1.0e8, 2.0e8, 3.0e8, 5.0e8, 1.0e9], label: "rub stiffness k_c (N/m)"}
    variants:
      linear:
        group: group2
        case:
          supports: {variant: linear, sfds: []}
          rub: {enabled: true, n_blades: 20, friction: 0.3, gap: 1.0e-6, depth: 5.0e-6, angle_deg: 180.0, half_width_deg: 5.0}
      nonlinear:
        group: group2
        case:
          rub: {enabled: true}
    sweep: {rpm_start: 6300.0, rpm_stop: 42300.0, rpm_step: 900.0, chunk_size: 41}
    node: 5
    spool: rotor1

# Section 4.1.1: varying-compliance vibration at omega1 = 900 rpm, omega2 = 600 rpm
vc:
  rpm: 900.0
  group: group1
  case:
    record_nodes: [1, 7, 9, 10, 13, 15]
  figures:
    fig08: {nodes: [1, 7], rotor: rotor1}
    fig09: {nodes: [9, 10, 13, 15], rotor: rotor2}

# Section 4.1.3: SFD parameter steps; each step keeps the value chosen in the previous one.
# Efficiency = 1 - A / A0, A = steady peak-to-peak y displacement of the node, A0 the same
# engine without oil film (no SFD; squirrel cages kept).
sfd:
  group: group1
  case:
    integration: {max_transient_revolutions: 1500}  # from the static equilibrium, lightly damped without oil film
  # evaluated where the node of the engine without oil film peaks on a run-up, at its own spool's
  # order, found by run-up sweeps over search_rpm (rpm of the target's spool; coarse step, then
  # step/4 around the peak), and at the paper's first critical speed for comparison; every case
  # reaches its speed by a run-up on the search's path from the bottom of search_rpm, and is also
  # run from the static equilibrium at that speed (the other branch where two responses coexist)
  targets:
    rotor1: {node: 5, spool: rotor1, paper_rpm: 10800.0, search_rpm: [7500.0, 15000.0], search_step_rpm: 250.0,
             table: table6, figure: fig12}
    rotor2: {node: 14, spool: rotor2, paper_rpm: 10200.0, search_rpm: [6000.0, 13500.0], search_step_rpm: 250.0,
             table: table7, figure: fig13}
  steps:
    a: {key: clearance, values: [2.0e-4, 1.0e-4, 5.0e-5], fixed: {mu: 3.8e-3, length: 0.015, radius: 0.04}}
    b: {key: mu, values: [3.8e-3, 7.6e-3, 1.14e-2], fixed: {clearance: 1.0e-4, length: 0.015, radius: 0.04}}
    c: {key: length, values: [0.010, 0.015, 0.020], fixed: {clearance: 1.0e-4, mu: 1.14e-2, radius: 0.04}}
    d: {key: radius, values: [0.040, 0.045, 0.050], fixed: {clearance: 1.0e-4, mu: 1.14e-2, length: 0.020}}

# Periodic orbits by shooting along speed: `snakemake -j2 branches` (not in the default target).
# On the nonlinear supports with 1 um clearance the study's step (256 per revolution) leaves the
# outer rings' contacts unresolved and the full state is not periodic at it; at 4096 steps per
# revolution the rings' motion has converged and where the settled state's largest Lyapunov
# exponent is not positive the orbit is found (README, "Periodic orbits"): those studies are shot
# at that step (assumed, from benchmarks/ring_rattling.py), on a coarser grid (a speed there costs
# about a minute). Where the exponent is positive the branch says so per speed. extra_rpm: the
# speeds where the paper names a bifurcation (config/paper_regimes.yaml, in reference-spool rpm;
# Fig 11a's 27300 rpm of rotor2 is 40950, Fig 11c's 20400 is 30600), so that each is measured
# where it is named; every study with a named local bifurcation has a branch (Figs 10a/11a,
# 10b/11b, 10c/11c, 14a, 15a, 16a), the nonlinear-support ones at 4096 steps per revolution.
orbits:
  studies:
    linrub_kc_high: {}
    linrub_kc_low: {}
    norub_g1_c1um: {steps_per_revolution: 4096, rpm_step: 1800.0, extra_rpm: [14400.0, 40950.0]}
    nlrub_r15_c1um: {steps_per_revolution: 4096, rpm_step: 1800.0, extra_rpm: [21000.0]}
    norub_g1_c10um: {steps_per_revolution: 4096, rpm_step: 1800.0, extra_rpm: [9450.0]}
    norub_g2_c1um: {steps_per_revolution: 4096, rpm_step: 1800.0, extra_rpm: [30600.0]}
  rpm_step: 600.0
  locate_tol_rpm: 10.0
