"""``colloidkit beyond``: the paper's model beyond its three orientations.

Scene (full mode): fcc (111) layers (``lattice.kind: fcc111``) at phi = 0.33, kappa = 2, full
Stokesian dynamics (lubrication cutoff 4, Ewald tolerance 1e-8), base constraint.

1. Orientation map: controlled-rate flow curves for shear angles theta on [-30, 30] (the distinct
   scenes: 0 = fcc1, 30 = fcc2, -30 = fcc2 sheared backwards) x shear rates; per theta the
   plateaus eta0, eta_inf, whether the stress falls anywhere, and its extrema (tau1*, rate1*,
   tau2*, rate2*). General angles average over nominal cycles (``period_exact: false``).
2. Polycrystal: equal-rate (Voigt) and equal-stress (Reuss) curves of a random in-plane
   orientation from the map (``colloidkit_studies.polycrystal``), their viscosity jumps, and
   the fraction of fcc2 grains in an fcc1/fcc2 mixture whose jump equals the experimental one.
3. Hysteresis: controlled-stress sweeps of fcc2 (theta = 30) up and down in stress, each run
   starting from the previous run's final lattice, from below tau2* to above the static yield
   stress (computed, ``colloidkit.workflows.properties``); where the shear rate jumps, refined by
   bisection, beside tau1*, tau2* of the controlled-rate curve (refined by golden section).

``--quick`` (CI) uses far-field hydrodynamics, 3 angles, 4 rates and few cycles: its numbers
check the pipeline, not the physics. Every sweep is resumable (config-hash keyed). Units: stress
3 eps psi^2/a^2, rates 3 eps psi^2/(eta_s a^2), viscosity eta_s. The paper's numbers
(``plugins/colloidkit_studies/reference/paper_tables.yaml``) appear only beside the
computed ones in the report.

Modules: ``scene`` (settings, the scene, how runs are stored), ``orientations`` (the map),
``bounds`` (polycrystal), ``hysteresis``, ``study`` (the driver), ``figures``, ``report``.
"""

from colloidkit_studies.beyond.scene import FULL, QUICK, Settings, scene, settings_for
from colloidkit_studies.beyond.study import beyond

__all__ = ["FULL", "QUICK", "Settings", "beyond", "scene", "settings_for"]
