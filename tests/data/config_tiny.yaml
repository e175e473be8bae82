# A tiny study for the end-to-end workflow test: a few speeds, short records.
engine: config/engine.yaml
results: results  # its own working directory (--directory): no paper results to keep apart
support_groups:
  group1: {cage1: 1.0e8, cage2: 2.5e7, cage3: 2.5e7, cage4: 2.5e7, cage5: 1.0e8, cage6: 2.5e7}
  group2: {cage1: 5.0e7, cage2: 1.5e7, cage3: 1.5e7, cage4: 1.0e7, cage5: 5.0e7, cage6: 1.5e7}
defaults:
  speed_ratio: 1.5
  supports: {variant: nonlinear, sfds: [sfd2, sfd3, sfd4, sfd6]}
  bearing_clearance: 1.0e-6
  unbalance: [{node: 5, value: 1.0e-5}, {node: 14, value: 2.0e-5}]
  rub: {enabled: false}
  integration: {steps_per_revolution: 128, max_transient_revolutions: 6, record_revolutions: 6}
  record_nodes: [5, 14]
sweep: {rpm_start: 20000.0, rpm_stop: 26000.0, rpm_step: 3000.0, chunk_size: 2, first_max_transient_revolutions: 10}
studies:
  norub:
    description: "tiny: no rub"
    group: group1
    figures: {fig10a: {node: 5, spool: rotor1}, fig11a: {node: 14, spool: rotor2}}
  rub:
    description: "tiny: nonlinear supports + rub"
    group: group2
    case: {rub: {enabled: true, k_c: 1.0e9}}
    figures: {fig16a: {node: 5, spool: rotor1}}
  linrub:
    description: "tiny: linear supports + rub (periodic orbits by shooting)"
    group: group2
    case: {supports: {variant: linear, sfds: []}, rub: {enabled: true, k_c: 1.0e9}}
    figures: {fig14a: {node: 5, spool: rotor1}}
orbits: {studies: {linrub: {}}, rpm_step: 3000.0}
conclusions:
  claims: config/paper_conclusions.yaml
  roles: {norub_stiff_small: norub, nlrub_r15_small: rub, linrub_high: linrub}
vc:
  rpm: 3000.0
  group: group1
  case:
    integration: {max_transient_revolutions: 4, record_revolutions: 6}
    record_nodes: [1, 7, 9, 10, 13, 15]
  figures:
    fig08: {nodes: [1, 7], rotor: rotor1}
    fig09: {nodes: [9, 10, 13, 15], rotor: rotor2}
sfd:
  group: group1
  case: {integration: {max_transient_revolutions: 6, record_revolutions: 6}}
  targets:
    rotor1: {node: 5, spool: rotor1, paper_rpm: 10800.0, search_rpm: [10000.0, 12000.0], search_step_rpm: 1000.0,
             table: table6, figure: fig12}
    rotor2: {node: 14, spool: rotor2, paper_rpm: 10200.0, search_rpm: [9000.0, 11000.0], search_step_rpm: 1000.0,
             table: table7, figure: fig13}
  steps:
    a: {key: clearance, values: [2.0e-4, 1.0e-4], fixed: {mu: 3.8e-3, length: 0.015, radius: 0.04}}
