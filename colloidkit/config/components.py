"""The models a validated config names, built from the registry: the "assemble" step.

Pure construction (``Cls(params)`` for each plugin section); nothing is evaluated or compiled.
"""

from __future__ import annotations

from colloidkit.config.sections import Config
from colloidkit.core.interfaces import Constraint, Hydrodynamics, Integrator, Potential
from colloidkit.core.registry import Registry, registry

#: The plugin sections ``build_components`` builds, in the order it returns them.
COMPONENT_SECTIONS = ("potential", "hydrodynamics", "constraint", "integrator")


def build_components(config: Config, reg: Registry | None = None
                     ) -> tuple[Potential, Hydrodynamics, Constraint, Integrator]:
    """(potential, hydrodynamics, constraint, integrator) of ``config``, from ``reg`` (the
    installed plugins when None)."""
    reg = reg or registry()
    return tuple(reg.get(section, getattr(config, section).kind)(getattr(config, section).params)
                 for section in COMPONENT_SECTIONS)
