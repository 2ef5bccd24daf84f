"""pluggy hook specifications for colloidkit plugins (prefix ``colloidkit_``).

A plugin package declares an entry point in the group ``colloidkit`` pointing at a module that
implements some of these hooks with ``@colloidkit.core.hookspecs.hookimpl``. The built-in models use
exactly the same mechanism. Each ``colloidkit_register_*`` hook returns a list of component
classes; the class attribute ``name`` is the key users write after ``kind:`` in a config.
"""

from __future__ import annotations

import pluggy

PROJECT = "colloidkit"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def colloidkit_register_potentials() -> list[type]:
    """Return Potential subclasses (``colloidkit.core.interfaces.Potential``)."""


@hookspec
def colloidkit_register_hydrodynamics() -> list[type]:
    """Return Hydrodynamics subclasses (``colloidkit.core.interfaces.Hydrodynamics``)."""


@hookspec
def colloidkit_register_constraints() -> list[type]:
    """Return Constraint subclasses (``colloidkit.core.interfaces.Constraint``)."""


@hookspec
def colloidkit_register_integrators() -> list[type]:
    """Return Integrator subclasses (``colloidkit.core.interfaces.Integrator``)."""


@hookspec(firstresult=True)
def colloidkit_compiled_rate(potential, hydrodynamics, relaxation_basis, stress_controlled,
                             control):
    """A ``colloidkit.core.compiled.CompiledRate`` for this potential and hydrodynamics, or None.

    ``relaxation_basis`` (5x3x3) is the linear constraint's image of the E^xF basis tensors
    (``simulation.linear_relaxation_basis``); ``stress_controlled`` and ``control`` set the
    flow. The first plugin that returns one is used; it must reproduce the component-by-
    component state rate exactly. Return None for any combination it does not compile.
    """


@hookspec
def colloidkit_register_commands(cli) -> None:
    """Add click commands to the ``colloidkit`` command group ``cli`` (``cli.add_command``)."""


@hookspec
def colloidkit_register_monitors() -> list[type]:
    """Return Monitor subclasses (``colloidkit.core.interfaces.Monitor``); every registered
    monitor is built as ``Cls()`` for every run and asked after the built-in ones."""
