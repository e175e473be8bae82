# A study of the example rub rig (engine.yaml beside this file), run with
#   snakemake -j2 --configfile examples/rub_rig/study.yaml --directory examples/rub_rig/run
# from the repository root: run-up sweeps without and with the blade rub, and the rub
# stiffness mapped against speed. Not the paper's engine, so no comparison with the paper.
engine: examples/rub_rig/engine.yaml
paper: false
results: results  # in its own working directory (--directory above)
support_groups:
  soft: {cage_drive: 1.0e7, cage_free: 5.0e7}
defaults:
  supports: {variant: nonlinear, sfds: [sfd_drive]}
  unbalance: [{node: 4, value: 2.0e-5}]
  rub: {enabled: false}
  integration: {steps_per_revolution: 256, max_transient_revolutions: 200}
  record_nodes: [4, 1]
sweep: {rpm_start: 3000.0, rpm_stop: 12000.0, rpm_step: 500.0, chunk_size: 19, first_max_transient_revolutions: 300}
studies:
  no_rub:
    description: "rub rig without rub: the first critical speed through the SFD"
    group: soft
    figures: {rig_disk_no_rub: {node: 4, spool: shaft}}
  rub:
    description: "rub rig with the blades rubbing the casing"
    group: soft
    case: {rub: {enabled: true}}
    figures: {rig_disk_rub: {node: 4, spool: shaft}, rig_journal_rub: {node: 1, spool: shaft}}
maps:
  rig_rub_stiffness:
    description: "rub rig: rub stiffness against speed"
    parameter: {key: rub.k_c, values: [1.0e8, 1.0e9], label: "rub stiffness k_c (N/m)"}
    variants:
      nonlinear: {group: soft, case: {rub: {enabled: true}}}
    sweep: {rpm_step: 1500.0, chunk_size: 7}
    node: 4
    spool: shaft
