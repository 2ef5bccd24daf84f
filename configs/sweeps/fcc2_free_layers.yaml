# fcc2 (phi = 0.33, kappa = 2, full SD) with three (111) layers per periodic cell, each free to
# move on its own (constraint free: the cell follows the imposed shear; the particles move with
# the N-body mobility problem), against the one-particle base-constraint curve
# (configs/sweeps/fcc2_dilute_rates.yaml's rates, configs/fcc2_full.yaml). docs/many_particles.md.
base: ../fcc2_full.yaml
set:
  constraint: {kind: free}
  lattice.cells: [1, 1, 3]
  run.max_cycles: 60
axes:
  flow.shear_rate: [1.0e-4, 3.0e-4, 1.0e-3, 2.0e-3, 3.3e-3, 5.5e-3, 1.0e-2, 3.0e-2, 0.1, 0.3, 1.0]
out: ../../runs/fcc2_free_layers
