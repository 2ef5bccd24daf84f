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
    """The fused state rate (``hydrodynamics.fused``) for the built-in lattice-sum potentials
    with the built-in far-field or Stokesian hydrodynamics (exact types, so that a subclass
    overriding a method keeps the component path); None for anything else."""
    import sys

    stokesian = sys.modules.get("colloidkit_builtin.hydrodynamics.stokesian")
    kernels = sys.modules.get("colloidkit_builtin.electrostatics.kernels")
    if stokesian is None or kernels is None:  # neither is in use
        return None
    if type(hydrodynamics) not in (stokesian.FarField, stokesian.Stokesian):
        return None
    lattice_sum = kernels.LatticeSumPotential
    if not (isinstance(potential, lattice_sum)
            and potential.code in (kernels.DEBYE_HUCKEL, kernels.DERJAGUIN)
            and type(potential).lattice_sums is lattice_sum.lattice_sums
            and type(potential).energy_and_stress is lattice_sum.energy_and_stress):
        return None
    from colloidkit_builtin.hydrodynamics.fused import compiled_rate

    return compiled_rate(potential, hydrodynamics, relaxation_basis, stress_controlled, control)
