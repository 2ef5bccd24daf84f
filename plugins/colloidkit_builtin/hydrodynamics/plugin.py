"""Registers the built-in hydrodynamics models through the public hook.

Importing this module is cheap: each model's heavy kernels are imported by the model itself
when it is built, so a dilute run never touches the Stokesian code.
"""

from colloidkit.core.hookspecs import hookimpl


@hookimpl
def colloidkit_register_hydrodynamics():
    from colloidkit_builtin.hydrodynamics.dilute import Dilute
    from colloidkit_builtin.hydrodynamics.stokesian import FarField, Stokesian

    return [Dilute, FarField, Stokesian]


@hookimpl
def colloidkit_register_commands(cli):
    from colloidkit_builtin.hydrodynamics.commands import resistance_functions

    cli.add_command(resistance_functions)


@hookimpl
def colloidkit_compiled_rate(potential, hydrodynamics, relaxation_basis, stress_controlled,
                             control):
    """The fused state rate (``hydrodynamics.fused``) of a potential and a hydrodynamics model
    that both declare compiled kernels (``colloidkit.core.compiled.kernel_spec``: a subclass
    overriding a method its kernel computes keeps the component path); None otherwise."""
    from colloidkit.core.compiled import kernel_spec

    potential_kernel, hydrodynamics_kernel = kernel_spec(potential), kernel_spec(hydrodynamics)
    if potential_kernel is None or hydrodynamics_kernel is None:
        return None
    from colloidkit_builtin.hydrodynamics.fused import compiled_rate

    return compiled_rate(potential, hydrodynamics, potential_kernel, hydrodynamics_kernel,
                         relaxation_basis, stress_controlled, control)
