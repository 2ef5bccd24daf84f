# bcc (110) layers sheared along <111>, dilute hydrodynamics, controlled shear stress
# (above the dilute static yield stress 0.0585, CONVENTIONS.md).
lattice:
  kind: bcc
  phi: 0.33
  perturbation: 0.001
  seed: 1
potential:
  kind: debye_huckel
  kappa: 2.0
hydrodynamics:
  kind: dilute
constraint:
  kind: base
flow:
  mode: stress
  shear_stress: 0.08
integrator:
  kind: auto
  rtol: 1.0e-6   # docs/accuracy.md: time averages within ~1e-5 of tighter settings
  atol: 1.0e-9
