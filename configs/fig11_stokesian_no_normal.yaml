# Fig. 11 ablation: fcc2, phi = 0.33, kappa = 2, normal motions forbidden, hydrodynamics = stokesian.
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
  kind: stokesian
  ewald_tol: 1.0e-8
  lubrication_cutoff: 4.0   # centre separation r/a; pairs closer get R2B - R2B_inf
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
