"""Registers the built-in electrostatic potentials through the public ``colloidkit`` hooks."""

from __future__ import annotations

from colloidkit.core.hookspecs import hookimpl


@hookimpl
def colloidkit_register_potentials() -> list[type]:
    """Debye-Hueckel (``debye_huckel``) and Derjaguin (``derjaguin``) pair potentials."""
    from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel
    from colloidkit_builtin.electrostatics.derjaguin import Derjaguin

    return [DebyeHuckel, Derjaguin]
