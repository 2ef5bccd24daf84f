# Fig. 11 ablation: fcc2, phi = 0.33, kappa = 2, normal motions forbidden, hydrodynamics = far_field.
# No_normal constraint (the layer spacing is held), controlled rate; the three files differ only there.
# Gray & Bonnecaze (1998) Fig. 11: the stress anomaly with multibody hydrodynamics only (docs/reproduction.md).
lattice:
  kind: fcc2
  phi: 0.33
  perturbation: 0.001   # symmetry-breaking kick to x3 (units of a), seeded
  seed: 1
potential:
  kind: debye_huckel
  kappa: 2.0
hydrodynamics:
  kind: far_field
  ewald_tol: 1.0e-8
constraint:
  kind: no_normal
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
