# Ablation of the paper's central scene (configs/fcc2_full.yaml: fcc2, phi = 0.33, kappa = 2,
# shear rate 0.01): the three hydrodynamic approximations x two allowed-motion constraints.
# Switching hydrodynamics.kind drops the Stokesian parameters the other kinds do not take
# (a one-line note on stderr says which). `colloidkit plot` draws it as grouped bars
# (figures/ablation.png).
base: ../fcc2_full.yaml
axes:
  hydrodynamics.kind: [dilute, far_field, stokesian]
  constraint.kind: [base, no_normal]
out: ../../runs/fcc2_full_ablation
