# Check of configs/sweeps/fcc2_free_layers.yaml at the rates of the one-particle stress maximum
# and minimum: another initial kick (lattice.seed 2), twice the cycles, tenfold tighter
# integrator tolerances.
base: ../fcc2_full.yaml
set:
  constraint: {kind: free}
  lattice.cells: [1, 1, 3]
  lattice.seed: 2
  run.max_cycles: 120
  integrator.rtol: 1.0e-7
  integrator.atol: 1.0e-10
axes:
  flow.shear_rate: [3.3e-3, 5.5e-3]
out: ../../runs/fcc2_free_layers_check
