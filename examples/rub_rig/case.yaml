# One operating point of the example rub rig, for `rotorstudy run` (from the repository root):
#   rotorstudy run examples/rub_rig/case.yaml --speed 9000 -o examples/rub_rig/run/case_9000rpm.nc
#   rotorstudy plot examples/rub_rig/run/case_9000rpm.nc
# A case file's `engine` is relative to the case file (a study config's is relative to the
# repository root); the keys are those of config/README.md, "Case file".
engine: engine.yaml
supports:
  variant: nonlinear
  sfds: [sfd_drive]
  springs: {cage_drive: {kx: 1.0e7, ky: 1.0e7}, cage_free: {kx: 5.0e7, ky: 5.0e7}}  # the study's "soft" group
unbalance: [{node: 4, value: 2.0e-5}]
rub: {enabled: true}
integration: {steps_per_revolution: 256, max_transient_revolutions: 200}
record_nodes: [4, 1]
