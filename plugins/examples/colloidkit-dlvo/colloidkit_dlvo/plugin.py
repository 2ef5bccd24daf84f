"""Hook implementations: the module the ``colloidkit`` entry point names.

Importing it must stay cheap (every colloidkit command loads every plugin), so the potential and
its numba kernels are imported inside the hook.
"""

from __future__ import annotations

from colloidkit.core.hookspecs import hookimpl


@hookimpl
def colloidkit_register_potentials() -> list[type]:
    """The DLVO potential, selected in a config by ``potential: {kind: dlvo, ...}``."""
    from colloidkit_dlvo.potential import DLVO

    return [DLVO]
