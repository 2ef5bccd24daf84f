# The fcc2 stress maximum and minimum (configs/fcc2_full.yaml: fcc2, phi = 0.33, kappa = 2,
# full SD) against the level of what breaks the centre-line symmetry. Below the minimum the
# symmetric orbit amplifies perturbations by 1e5-1e9 within a cycle, so the run continues under
# persistent noise of the level run.symmetry_breaking (docs/accuracy.md, 'Steady means stable')
# and the averages depend on it. `colloidkit plot` draws the band over the levels
# (figures/symmetry_band.png).
base: ../fcc2_full.yaml
axes:
  flow.shear_rate: [0.001, 0.002, 0.0033, 0.0055, 0.01]
  run.symmetry_breaking: [1.0e-8, 1.0e-6, 1.0e-4]
out: ../../runs/fcc2_symmetry_band
