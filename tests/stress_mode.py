"""Checks of controlled-stress results from what a run computed, never from its input.

The summary of a stress-mode run carries the imposed stress back as ``shear_stress`` (copied
from the config), so comparing that with the imposed value cannot fail. What the run computed
is (a) the time series, evaluated at every stored step by the component-by-component right-hand
side (``Scene.instant``), where S12(t) must equal the imposed stress, and (b) the time integrals
of the ODE state, to which every integrator stage contributes (in compiled code when a plugin
offers it, ``colloidkit.core.compiled``): eta = <S12> / <rate> from them, so eta <rate> is the
computed mean stress and must equal it too. Both hold to round-off for every hydrodynamics.
"""

from __future__ import annotations

import numpy as np

#: Every hydrodynamics a stress-mode test family runs (``dilute`` alone hides R_TE terms that
#: vanish for a constant isotropic resistance, e.g. that of the constraint's relaxation).
HYDRODYNAMICS = ("dilute", "far_field", "stokesian")
#: Round-off bound for the imposed stress met by the rate solve (measured <= 4e-16 per step,
#: <= 1.1e-15 for the mean, bcc phi 0.33 at tau 0.1 with each hydrodynamics).
EXACT = 1e-12


def assert_meets_imposed_stress(result, tau: float) -> None:
    """S12(t) = tau at every stored step, and eta <rate> = tau over the averaged cycles."""
    s12 = result.series["S"][:, 0, 1]
    assert len(s12) >= 2 and np.all(np.isfinite(s12))
    worst = float(np.max(np.abs(s12 - tau)))
    assert worst <= EXACT * abs(tau), f"S12(t) misses the imposed {tau:g} by up to {worst:.3g}"
    # the parts add up: S12 = T12 + tau_el at every step
    parts = result.series["T12"] + result.series["tau_el"]
    assert np.allclose(parts, s12, rtol=0.0, atol=EXACT * abs(tau))
    s = result.summary
    if s["flowing"]:
        mean = s["viscosity"] * s["shear_rate"]
        assert abs(mean - tau) <= EXACT * abs(tau), (
            f"eta <rate> = {mean!r} from the time integrals against the imposed {tau!r}")
