"""Registers the built-in integrators through the same hook a third-party plugin uses."""

from __future__ import annotations

from colloidkit.core.hookspecs import hookimpl
from colloidkit.core.interfaces import Integrator
from colloidkit.integrators.auto import Auto
from colloidkit.integrators.rk import CashKarp, DormandPrince
from colloidkit.integrators.rkc import RKC
from colloidkit.integrators.stiff import BDF, LSODA, Radau


@hookimpl
def colloidkit_register_integrators() -> list[type[Integrator]]:
    """cash_karp, dopri5, rkc, bdf, radau, lsoda and auto (the default)."""
    return [CashKarp, DormandPrince, RKC, BDF, Radau, LSODA, Auto]
