"""Registers the built-in constraints through the public hook."""

from colloidkit.core.hookspecs import hookimpl


@hookimpl
def colloidkit_register_constraints():
    from colloidkit_builtin.constraints.allowed_motions import (
        Base,
        Free,
        NoNormal,
        RotatingLayers,
    )

    return [Base, NoNormal, RotatingLayers, Free]
