# fcc (111) layers sheared along <211> (fcc2), dilute hydrodynamics, controlled shear rate.
lattice:
  kind: fcc2
  phi: 0.33
  perturbation: 0.001   # symmetry-breaking kick to x3 (units of a), seeded
  seed: 1
potential:
  kind: debye_huckel
  kappa: 2.0
hydrodynamics:
  kind: dilute
constraint:
  kind: base
flow:
  mode: rate
  shear_rate: 0.01
integrator:
  kind: auto
  rtol: 1.0e-6   # docs/accuracy.md: time averages within ~1e-5 of tighter settings
  atol: 1.0e-9
run:
  cycles: 3
  steady_tol: 1.0e-3
