"""``colloidkit reproduce``: the paper's Tables I-V and figures, each number beside the paper's.

Studies (full SD, base constraint, phi = 0.33, kappa = 2 unless stated):
- Table II static column: G0 of every row (exact lattice sums).
- static yield stress tau_sy of each lattice by flow/no-flow bisection on controlled-stress runs.
- Fig. 4 in both flow modes, one sweep: controlled-rate curves of bcc, fcc1, fcc2 (plateaus
  eta0, eta_inf, shear-thinning bounds; the fcc2 stress maximum and minimum refined by adding
  rate midpoints around them, ``REFINE_ROUNDS``) and controlled-stress curves from just above
  each computed tau_sy; time-averaged N1, N2 at both rate ends (Table I); run figures of chosen
  runs (Figs. 5-7, 12, 13) and the electrostatic stress peaks of fcc1 at rate 0.001 (Fig. 12).
- the hydrodynamics ablation of Fig. 11 (fcc2, no_normal: stokesian, far_field, dilute).
- Tables III-V (full mode): controlled-rate curves of the other Table II rows on rate grids
  scaled by G0 / eta_hf (both computed: exact lattice sum, high-frequency viscosity of the
  initial lattice), their critical values per row (Table II) and scaled by G0 and eta_inf
  (Tables III-V), and the mean and spread across rows beside the paper's (Figs. 8-10).
Every sweep is resumable (``colloidkit.workflows.sweep``); the report records the CPU time spent.
``--quick`` (what CI runs) takes a few rates at phi = 0.33, two fcc2 stresses and one extra fcc2
row with dilute hydrodynamics.

Modules: ``settings`` (scenes, grids), ``records`` (comparison rows, curves, critical values),
``curves`` (flow curves as sweeps and what they give), ``fig4``, ``studies`` (statics, yield
stresses, Fig. 11, symmetry breaking), ``tables`` (Tables III-V), ``report``, ``study`` (the
driver).
"""

from colloidkit_studies.reproduce.settings import BASE_SCENE
from colloidkit_studies.reproduce.study import reproduce

__all__ = ["BASE_SCENE", "reproduce"]
